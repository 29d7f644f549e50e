"""Telemetry ingest and alert latency: the real telemetry service against the straightforward reference.

Both run on a Mosquitto of their own, tuned as deployed, and the machine's Redis. Ours is the shipped service:
two ``python -m wow_telemetry`` processes on one shared subscription, with a show set active through the real
show store, so every sample is checked for deviation. The load is pre-serialised Telemetry for N vessels at
10 Hz from a separate process (the fleet), offered at a fixed rate; "sustained" means the service handled at
least 98 % of what was offered over the window.

Figures:
- ingest: messages per second handled, ours vs the naive reference, at 30,000 msg/s offered (3,000 vessels);
- alert latency: 200 vessels at 10 Hz (2,000 msg/s) plus a probe vessel at 10 Hz whose battery flips every
  0.5 s; the time from the first flipped sample's publish to the alert event coming back, p50 and p99.
"""

from __future__ import annotations

import contextlib
import dataclasses
import multiprocessing as mp
import os
import queue
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import httpx
import numpy as np
import paho.mqtt.client as paho
from paho.mqtt.enums import CallbackAPIVersion
from wow_cli.stack.ports import free_port
from wow_proto import topics
from wow_proto.events import Event
from wow_proto.examples import project, telemetry
from wow_proto.fleet import ActiveShow
from wow_proto.ids import vessel_ids
from wow_proto.show_sampler import Show
from wow_proto.store import ShowUpload
from wow_proto.timebase import gps_from_unix
from wow_vessel.sim import testshow

from bench.common import REPEAT, machine, private_broker, report
from tests.support.serving import wait_until_ready


def _mqtt() -> str:
    """The broker under test; read at call time, so the spawned fleet sees what run() set."""
    return os.environ.get("WOW_BENCH_MQTT", "mqtt://127.0.0.1:1883")


REDIS = os.environ.get("WOW_BENCH_REDIS", "redis://127.0.0.1:6379/0")
TOKEN = "bench-token-123456"
SHOW_S = 20.0
SHOW_START_GPS_S = 1_450_000_000.0
"""[s; GPS time]"""
FLIP_S = 0.5
"""How long the probe's battery stays low, then high [s]."""


def _serve(module: str, prefix: str, port: int, data: Path, **extra: str) -> subprocess.Popen[bytes]:
    name = module.removeprefix("wow_").upper()
    env = os.environ | {
        f"WOW_{name}_{k}": v
        for k, v in {
            "DEV_MODE": "true",
            "API_TOKEN": TOKEN,
            "REDIS_URL": REDIS,
            "REDIS_PREFIX": prefix,
            "MQTT_URL": _mqtt(),
            "PORT": str(port),
            "DATA_DIR": str(data / f"{module}-{port}"),
            "LOG_LEVEL": "WARNING",
            **extra,
        }.items()
    }
    log = _log(data, module, port).open("wb")
    return subprocess.Popen([sys.executable, "-m", module], env=env, stdout=log, stderr=log)


def _log(data: Path, module: str, port: int) -> Path:
    return data / f"{module}-{port}.log"


def _ready(proc: subprocess.Popen[bytes], module: str, port: int, data: Path) -> None:
    """Wait for a service `_serve` started, or fail with its log."""
    wait_until_ready(f"http://127.0.0.1:{port}", proc, _log(data, module, port))


@contextlib.contextmanager
def _stack(show_raw: bytes, workers: int) -> Iterator[list[str]]:
    """The show store plus `workers` telemetry processes, with the show stored and set active."""
    prefix = f"bench-{uuid.uuid4().hex[:8]}"
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp)
        store_port = free_port()
        procs = [_serve("wow_showstore", prefix, store_port, data)]
        store = f"http://127.0.0.1:{store_port}"
        ports = [free_port() for _ in range(workers)]
        procs += [_serve("wow_telemetry", prefix, p, data, SHOWSTORE_URL=store) for p in ports]
        urls = [f"http://127.0.0.1:{p}" for p in ports]
        try:
            _ready(procs[0], "wow_showstore", store_port, data)
            for proc, port in zip(procs[1:], ports, strict=True):
                _ready(proc, "wow_telemetry", port, data)
            auth = {"Authorization": f"Bearer {TOKEN}"}
            doc = project().model_copy(update={"id": str(uuid.uuid4())})
            httpx.post(
                f"{store}/v1/projects", content=doc.model_dump_json(), headers=auth | _JSON
            ).raise_for_status()
            upload = ShowUpload(project_revision=1, show=show_raw)
            httpx.post(
                f"{store}/v1/projects/{doc.id}/shows",
                content=upload.model_dump_json(),
                headers=auth | _JSON,
                timeout=120,
            ).raise_for_status()
            active = ActiveShow(
                content_hash=Show.from_bytes(show_raw).header.content_hash, start_gps_time_s=0.0
            )
            httpx.put(
                f"{urls[0]}/v1/active-show",
                content=active.model_dump_json(),
                headers=auth | _JSON,
                timeout=120,
            ).raise_for_status()
            time.sleep(3.0)  # the other workers pick the active show up from Redis
            yield urls
        finally:
            _stop(procs)


_JSON = {"Content-Type": "application/json"}


def _stop(procs: list[subprocess.Popen[bytes]]) -> None:
    for p in procs:
        p.terminate()
    for p in procs:
        try:
            p.wait(20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(5)


def _handled(urls: list[str]) -> int:
    total = 0
    for url in urls:
        text = httpx.get(f"{url}/metrics", timeout=10).text
        # Stored, not received: a sample counts once it was validated, scored against the show and written.
        m = re.search(r"wow_telemetry_samples_stored_total ([0-9.e+]+)", text)
        total += int(float(m.group(1))) if m else 0
    return total


# ---- the fleet: a load generator in its own process ---------------------------------------------------
def _payloads(n: int, show: Show | None) -> list[tuple[str, list[bytes]]]:
    """Ten pre-serialised samples per vessel, on its show track, at show times a second apart."""
    base = telemetry()
    out = []
    for vid in vessel_ids(n):
        rows = []
        for k in range(10):
            t_show = 5.0 + k
            state = base.state
            if show is not None:
                s = show.state_at(vid, t_show)
                state = state.model_copy(
                    update={"x_m": s.x_m + 0.01, "y_m": s.y_m, "heading_rad": s.heading_rad}
                )
            sample = base.model_copy(
                update={"vessel_id": vid, "seq": k, "show_time_s": t_show, "state": state}
            )
            rows.append(sample.to_json_bytes())
        out.append((topics.telemetry(vid), rows))
    return out


@dataclasses.dataclass(frozen=True)
class Fleet:
    """A fleet's load, built once per bench run: the show it flies and its ticks, framed (`_ticks`)."""

    n: int
    show_raw: bytes
    ticks: Path

    @classmethod
    def build(cls, n: int) -> Fleet:
        show_raw = testshow.build(n, SHOW_S)
        return cls(n, show_raw, _ticks(n, show_raw))


def _ticks(n: int, show_raw: bytes | None) -> Path:
    """The fleet's ten ticks, framed once and written to a file the fleet process reads.

    Built in the parent, before any service starts, so the sampling and serialising of 30,000 payloads never
    competes with the services during a measured window (it took longer than the window itself)."""
    show = Show.from_bytes(show_raw) if show_raw else None
    payloads = _payloads(n, show)
    ticks = [b"".join(_publish_frame(topic, rows[k]) for topic, rows in payloads) for k in range(10)]
    fd, name = tempfile.mkstemp(prefix=f"wow-fleet-{n}-", suffix=".bin")
    with os.fdopen(fd, "wb") as fh:
        for tick in ticks:
            fh.write(len(tick).to_bytes(8, "big") + tick)
    return Path(name)


def _read_ticks(path: str) -> list[bytes]:
    raw, ticks, at = Path(path).read_bytes(), [], 0
    while at < len(raw):
        size = int.from_bytes(raw[at : at + 8], "big")
        ticks.append(raw[at + 8 : at + 8 + size])
        at += 8 + size
    return ticks


def _fleet(
    ticks_path: str, n: int, rate_hz: float, duration_s: float, started: Any, sent: Any, window: Any
) -> None:
    """The fleet: every vessel publishes at rate_hz, QoS 0, for duration_s.

    A load generator must cost the machine as little as it can, or it measures itself: on two cores a paho
    publisher offers about 18,000 msg/s and a gmqtt one 27,000 at half a core. So each tick's PUBLISH packets
    (MQTT 3.1.1, QoS 0: fixed header, topic, payload) were framed beforehand (`_ticks`) and go out in one
    write. Every payload is a real, pre-serialised ``Telemetry``. When the broker cannot take a tick in its
    period the write blocks and the fleet falls behind: what it offered is counted, not assumed. It leaves
    the times of its first and last write in `window` [s; time.monotonic, shared by every process]."""
    ticks = _read_ticks(ticks_path)
    addr = urlsplit(_mqtt())
    with socket.create_connection((addr.hostname or "127.0.0.1", addr.port or 1883)) as sock:
        sock.sendall(_connect_frame(f"fleet-{uuid.uuid4().hex[:6]}"))
        if sock.recv(4)[:1] != b"\x20":
            raise RuntimeError("the broker refused the fleet's connection")
        started.set()
        period, tick = 1.0 / rate_hz, 0
        t0 = time.monotonic()
        window[0] = t0
        while time.monotonic() - t0 < duration_s:
            sock.sendall(ticks[tick % 10])
            tick += 1
            sent.value = tick * n
            time.sleep(max(0.0, t0 + tick * period - time.monotonic()))
        window[1] = time.monotonic()
        sock.sendall(b"\xe0\x00")  # DISCONNECT


def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        n, b = divmod(n, 128)
        out.append(b | (0x80 if n else 0))
        if not n:
            return bytes(out)


def _utf8(text: str) -> bytes:
    raw = text.encode()
    return len(raw).to_bytes(2, "big") + raw


def _connect_frame(client_id: str) -> bytes:
    body = _utf8("MQTT") + bytes([4, 0x02]) + (30).to_bytes(2, "big") + _utf8(client_id)
    return b"\x10" + _varint(len(body)) + body


def _publish_frame(topic: str, payload: bytes) -> bytes:
    body = _utf8(topic) + payload
    return b"\x30" + _varint(len(body)) + body


@dataclasses.dataclass(frozen=True)
class Offered:
    """One round's load and what the side under test stored of it."""

    offered: int
    """Messages the fleet wrote."""
    send_s: float
    """From the fleet's first write to its last [s]."""
    stored: int
    """Samples stored from the first write to the end of the drain."""
    steady_rate: float
    """Samples stored per second while the load was on, after its first STEADY_AFTER_S [msg/s]."""

    @property
    def offered_rate(self) -> float:
        return self.offered / self.send_s if self.send_s > 0 else 0.0

    @property
    def kept_up(self) -> bool:
        """Stored at least SUSTAINED of what was offered: the side is not saturated at this load."""
        return self.stored >= SUSTAINED * self.offered > 0

    @property
    def rate(self) -> float:
        """What the side stores per second under this load [msg/s]. A side that kept up stored what came,
        so its rate is the offered rate (a steady rate read above it is the batches in flight at the first
        read catching up), and its capacity is at least that."""
        return min(self.steady_rate, self.offered_rate) if self.kept_up else self.steady_rate

    def row(self) -> dict[str, float]:
        return dataclasses.asdict(self) | {"offered_rate": round(self.offered_rate)}


SUSTAINED = 0.98
"""The share of the offered load a side must store to be said to sustain it."""
STEADY_AFTER_S = 3.0
"""The rate is read from this far into the load on: queues have filled, start-up transients passed [s]."""
DRAIN_S = 2.0
"""After the load stops, what was queued is stored for this long before the last count [s]."""


def _offer(fleet: Fleet, duration_s: float, count: Callable[[], int]) -> Offered:
    """Run the fleet for duration_s, reading the side's stored count as the load starts, STEADY_AFTER_S into
    it, as it ends and after DRAIN_S."""
    ctx = mp.get_context("spawn")
    started, sent, window = ctx.Event(), ctx.Value("q", 0), ctx.Array("d", 2)
    args = (str(fleet.ticks), fleet.n, 10.0, duration_s, started, sent, window)
    proc = ctx.Process(target=_fleet, args=args)
    proc.start()
    if not started.wait(120):
        proc.kill()
        raise RuntimeError("the fleet never connected")
    before = count()
    time.sleep(STEADY_AFTER_S)
    mid, t_mid = count(), time.monotonic()
    proc.join(duration_s + 120)
    if proc.exitcode != 0:
        raise RuntimeError(f"the fleet failed (exit {proc.exitcode})")
    end, t_end = count(), time.monotonic()
    time.sleep(DRAIN_S)
    after = count()
    return Offered(
        offered=int(sent.value),
        send_s=window[1] - window[0],
        stored=after - before,
        steady_rate=(end - mid) / max(t_end - t_mid, 1e-9),
    )


def ingest_ours(fleet: Fleet, duration_s: float, workers: int = 2) -> Offered:
    with _stack(fleet.show_raw, workers) as urls:
        return _offer(fleet, duration_s, lambda: _handled(urls))


@contextlib.contextmanager
def _reference_workers(show_raw: bytes, workers: int, *, alerts: bool) -> Iterator[list[Any]]:
    """The reference in `workers` processes on one shared subscription, with the same show to score; yields
    their stored counts (shared values each process updates ten times a second)."""
    from bench.ingest_reference import worker

    addr = urlsplit(_mqtt())
    ctx = mp.get_context("spawn")
    stop = ctx.Event()
    readies = [ctx.Event() for _ in range(workers)]
    counts = [ctx.Value("q", 0) for _ in range(workers)]
    prefix = f"bench-naive-{uuid.uuid4().hex[:6]}"
    procs = [
        ctx.Process(
            target=worker,
            args=(addr.hostname or "127.0.0.1", addr.port or 1883, REDIS, f"{prefix}-{k}", show_raw),
            kwargs={"ready": r, "stop": stop, "count": c, "alerts": alerts},
        )
        for k, (r, c) in enumerate(zip(readies, counts, strict=True))
    ]
    for proc in procs:
        proc.start()
    try:
        for r in readies:
            if not r.wait(60):
                raise RuntimeError("a reference worker never subscribed")
        time.sleep(0.5)
        yield counts
    finally:
        stop.set()
        for proc in procs:
            proc.join(30)
            if proc.is_alive():
                proc.kill()


def ingest_reference(fleet: Fleet, duration_s: float, workers: int = 2) -> Offered:
    with _reference_workers(fleet.show_raw, workers, alerts=False) as counts:
        return _offer(fleet, duration_s, lambda: sum(int(c.value) for c in counts))


# ---- alert latency -------------------------------------------------------------------------------------
def _probe_latencies(flips: int, background: Fleet) -> list[float]:
    """A probe vessel at 10 Hz like any other, its battery flipping low/high every FLIP_S, under background
    load; for each flip, the time from the first flipped sample's publish to the alert coming back [s].

    A flip whose alert does not come within its FLIP_S is missed (it is not in the list). An alert that
    arrives after a later flip began belongs to an earlier one and is dropped, never counted for the new
    flip (it would give a negative latency)."""
    addr = urlsplit(_mqtt())
    got: queue.Queue[tuple[float, Event]] = queue.Queue()
    listener = _client("probe-l")
    listener.on_message = lambda _c, _u, m: got.put((time.monotonic(), Event.model_validate_json(m.payload)))
    listener.connect(addr.hostname or "127.0.0.1", addr.port or 1883)
    listener.subscribe("wow/v1/events/telemetry/+", qos=1)
    listener.loop_start()
    probe = _client("probe")
    probe.connect(addr.hostname or "127.0.0.1", addr.port or 1883)
    probe.loop_start()
    ctx = mp.get_context("spawn")
    started, sent, window = ctx.Event(), ctx.Value("q", 0), ctx.Array("d", 2)
    fleet = ctx.Process(
        target=_fleet,
        args=(str(background.ticks), background.n, 10.0, flips * FLIP_S + 10, started, sent, window),
    )
    fleet.start()
    started.wait(120)
    base = telemetry().model_copy(update={"vessel_id": "probe-01", "show_time_s": None})
    seq = 0

    def send(low: bool) -> float:
        nonlocal seq
        battery = base.battery.model_copy(update={"state_of_charge": 0.05 if low else 0.9})
        sample = base.model_copy(
            update={"seq": seq, "battery": battery, "gps_time_s": float(gps_from_unix(time.time()))}
        )
        seq += 1
        t0 = time.monotonic()
        probe.publish(topics.telemetry("probe-01"), sample.to_json_bytes(), qos=0)
        return t0

    for _ in range(20):  # 2 s of healthy samples: every worker knows the probe
        send(False)
        time.sleep(0.1)
    latencies = []
    for k in range(flips):
        low = k % 2 == 0
        first = send(low)
        seen = False
        for tick in range(1, round(FLIP_S * 10)):
            deadline = first + tick * 0.1
            while not seen and (left := deadline - time.monotonic()) > 0:
                try:
                    at, ev = got.get(timeout=left)
                except queue.Empty:
                    break
                if (
                    at >= first
                    and getattr(ev.data, "vessel_id", None) == "probe-01"
                    and getattr(ev.data, "active", None) == low
                ):
                    latencies.append(at - first)
                    seen = True
            time.sleep(max(0.0, deadline - time.monotonic()))
            send(low)
    fleet.join(60)
    for c in (probe, listener):
        c.disconnect()
        c.loop_stop()
    return latencies


def _client(name: str) -> paho.Client:
    return paho.Client(
        CallbackAPIVersion.VERSION2, client_id=f"{name}-{uuid.uuid4().hex[:6]}", protocol=paho.MQTTv5
    )


def alerts_ours(flips: int, background: Fleet) -> list[float]:
    with _stack(background.show_raw, 2):
        return _probe_latencies(flips, background)


def alerts_reference(flips: int, background: Fleet) -> list[float]:
    """The reference in as many processes as ours, scoring the same show, publishing what it raises."""
    with _reference_workers(background.show_raw, 2, alerts=True):
        return _probe_latencies(flips, background)


def _pct(xs: list[float], q: float) -> float:
    return float(np.percentile(xs, q)) if xs else float("nan")


def run() -> None:
    with private_broker() as url:
        os.environ["WOW_BENCH_MQTT"] = url
        _run()


def _spread(values: list[float]) -> str:
    return f"{statistics.median(values):,.0f} ({min(values):,.0f}–{max(values):,.0f})"


def _run() -> None:
    n, duration = int(os.environ.get("WOW_BENCH_VESSELS", "3000")), float(os.environ.get("WOW_BENCH_S", "15"))
    rounds = max(REPEAT, int(os.environ.get("WOW_BENCH_ROUNDS", str(REPEAT))))
    fleet, background = Fleet.build(n), Fleet.build(200)
    try:
        _ingest_rounds(fleet, duration, rounds)
        _alert_rounds(background)
    finally:
        fleet.ticks.unlink()
        background.ticks.unlink()


def _ingest_rounds(fleet: Fleet, duration: float, rounds: int) -> None:
    n = fleet.n
    refs: list[Offered] = []
    ours: list[Offered] = []
    for _ in range(rounds):  # interleaved: the machine's drift hits both
        refs.append(ingest_reference(fleet, duration))
        print("reference", refs[-1].row(), flush=True)
        ours.append(ingest_ours(fleet, duration))
        print("ours", ours[-1].row(), flush=True)
    ours_rate, ref_rate = [o.rate for o in ours], [r.rate for r in refs]
    # Against a side that kept up the ratio is a lower bound: the load, not the side, set its rate.
    bound = "≥ " if all(o.kept_up for o in ours) else ""
    print(
        {
            "bench": f"ingest, {n} vessels at 10 Hz ({n * 10} msg/s asked), {duration:.0f} s, "
            "2 processes a side",
            "offered_msg_per_s": _spread([o.offered_rate for o in [*ours, *refs]]),
            "ours_msg_per_s": _spread(ours_rate),
            "reference_msg_per_s": _spread(ref_rate),
            "ratio": bound + f"{statistics.median(ours_rate) / max(statistics.median(ref_rate), 1e-9):.2f}",
            "ours_kept_up": f"{sum(o.kept_up for o in ours)}/{rounds} rounds",
            "reference_kept_up": f"{sum(r.kept_up for r in refs)}/{rounds} rounds",
            "ours_stored_pct": _spread([100 * o.stored / max(o.offered, 1) for o in ours]),
            "reference_stored_pct": _spread([100 * r.stored / max(r.offered, 1) for r in refs]),
            "rounds": rounds,
            "command": "uv run python -m bench ingest",
            "date": time.strftime("%Y-%m-%d"),
            "machine": machine(),
        },
        flush=True,
    )


def _alert_rounds(background: Fleet) -> None:
    flips = int(os.environ.get("WOW_BENCH_FLIPS", "200"))
    lat_ref = alerts_reference(flips, background)
    lat_ours = alerts_ours(flips, background)
    report(
        f"telemetry → alert latency at {background.n * 10:,} msg/s (p99 of the flips seen)",
        _pct(lat_ours, 99),
        _pct(lat_ref, 99),
        ours_p50_ms=round(_pct(lat_ours, 50) * 1e3, 1),
        ours_p99_ms=round(_pct(lat_ours, 99) * 1e3, 1),
        reference_p50_ms=round(_pct(lat_ref, 50) * 1e3, 1),
        reference_p99_ms=round(_pct(lat_ref, 99) * 1e3, 1),
        ours_missed=flips - len(lat_ours),
        reference_missed=flips - len(lat_ref),
        flips=flips,
        window_s=FLIP_S,
    )


if __name__ == "__main__":
    run()
