"""The agent's main loop, as it runs on a boat: sensors → agent → actuators, with the link at the edges.

Every IMU sample the agent estimates and drives the thrusters; every tenth it runs the 10 Hz work: the
commands and corrections that arrived, failsafes and the MPC, a telemetry sample, the status when it
changed. Show files are fetched on a worker thread (shore WiFi can be slow) and kept on disk by hash, so
the control loop never waits on the network. A dead link changes nothing in the loop: the show is on board.
"""

from __future__ import annotations

import logging
import threading
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from pydantic import ValidationError
from wow_proto.commands import Ack, Command, LoadShowArgs
from wow_proto.timebase import GpsSeconds

from wow_vessel.agent.core import VesselAgent
from wow_vessel.agent.report import status, telemetry
from wow_vessel.backend import Actuation, Backend, ClockReading, SensorBatch
from wow_vessel.link import VesselLink

log = logging.getLogger("wow_vessel.runtime")
IMU_PER_CONTROL = 10
MAX_SHOW_BYTES = 256 * 1024 * 1024


class SensorSource(Protocol):
    def poll(self) -> SensorBatch:
        """The samples since the last call; on hardware this blocks until the next IMU sample."""
        ...


Fetch = Callable[[str], bytes]


def http_fetch(url: str) -> bytes:
    with urllib.request.urlopen(url, timeout=30) as resp:  # noqa: S310 - the operator hands us the URL
        data: bytes = resp.read(MAX_SHOW_BYTES + 1)
    if len(data) > MAX_SHOW_BYTES:
        raise ValueError(f"show larger than {MAX_SHOW_BYTES} bytes")
    return data


@dataclass
class _Fetched:
    cmd: Command
    raw: bytes | None
    error: str | None


class AgentRuntime:
    def __init__(
        self,
        agent: VesselAgent,
        backend: Backend,
        sensors: SensorSource,
        link: VesselLink | None = None,
        *,
        show_dir: Path | None = None,
        fetch: Fetch = http_fetch,
    ) -> None:
        self.agent, self.backend, self.sensors, self.link = agent, backend, sensors, link
        self.show_dir, self.fetch = show_dir, fetch
        self.acks: list[Ack] = []
        """Every ack produced, newest last (also published when there is a link)."""
        self._steps = 0
        self._tele_seq = 0
        self.unreportable = 0
        """Telemetry samples the wire model refused (a non-finite estimate, say), and so never sent [1]."""
        self._last_status: tuple[object, ...] | None = None
        self._fetched: list[_Fetched] = []
        self._lock = threading.Lock()
        self.agent.gate.mark_start(backend.clock().gps_s)

    # ---- the loop ----------------------------------------------------------------------------------
    def step(self) -> None:
        """One IMU period; every tenth call also runs the 10 Hz work."""
        batch = self.sensors.poll()
        for s in batch.imu:
            self.agent.imu(s)
        for fix in batch.gnss:
            self.agent.gnss(fix)
        t = batch.imu[-1].t_s if batch.imu else float(self.backend.clock().gps_s)
        control = self._steps % IMU_PER_CONTROL == 0
        if self.link is not None and not self.link.inbox.empty():
            # Commands at the IMU rate, not the control rate: an abort or lights-off waits at most 10 ms.
            self._drain_inbox(self.backend.clock().gps_s)
        if control:
            self._control()
        out = self.agent.actuation(t)
        self.backend.actuate(out)
        if control and self.link is not None:
            self._report(self.backend.clock(), out)
        self._steps += 1

    def run(self, stop: threading.Event, max_steps: int | None = None) -> None:
        while not stop.is_set() and (max_steps is None or self._steps < max_steps):
            self.step()

    def _control(self) -> None:
        clock = self.backend.clock()
        self._finish_fetches(clock.gps_s)
        self.agent.control(clock, self.backend.battery_soc(), self.backend.device_faults())

    def _report(self, clock: ClockReading, out: Actuation) -> None:
        assert self.link is not None
        try:
            sample = telemetry(
                self.agent,
                self._tele_seq,
                clock,
                out,
                self.backend.battery_soc(),
                self.backend.battery_voltage_v(),
                self.link.stats(),
            )
        except ValidationError as exc:
            # A report that cannot be said must not stop the loop (the failsafes run in it): the status
            # still goes out, and the shore sees the gap in seq and goes stale on its own.
            self.unreportable += 1
            if self.unreportable in (1, 10, 100) or self.unreportable % 1000 == 0:
                n, seq = self.unreportable, self._tele_seq
                log.error("telemetry sample %d not sent (%d so far): %s", seq, n, exc)
            sample = None
        self._tele_seq += 1
        if sample is not None:
            self.link.telemetry(sample)
        key = (self.agent.mode, self.agent.player.content_hash if self.agent.player else None)
        if key != self._last_status:
            self._last_status = key
            self.link.status(status(self.agent, clock))

    # ---- commands ----------------------------------------------------------------------------------
    def submit(self, cmd: Command, now: GpsSeconds) -> Ack:
        """Run one command (from the link, or directly in tests) and publish its ack."""
        ack = self.agent.handle(cmd, now)
        self._emit(ack)
        pending = self.agent.take_pending_load()
        if pending is not None:
            self._start_fetch(pending)
        return ack

    def _drain_inbox(self, now: GpsSeconds) -> None:
        if self.link is None:
            return
        while not self.link.inbox.empty():
            item = self.link.inbox.get_nowait()
            if item.command is not None:
                self.submit(item.command, now)
            elif item.rtk is not None:
                self.backend.rtcm(item.rtk.rtcm)

    def _emit(self, ack: Ack) -> None:
        self.acks.append(ack)
        del self.acks[:-256]
        if self.link is not None:
            self.link.ack(ack)

    # ---- show fetch --------------------------------------------------------------------------------
    def _start_fetch(self, cmd: Command) -> None:
        assert isinstance(cmd.args, LoadShowArgs)
        cached = self._cached(cmd.args.content_hash)
        if cached is not None:
            self._fetched.append(_Fetched(cmd, cached, None))
            return
        threading.Thread(target=self._fetch_worker, args=(cmd,), daemon=True, name="show-fetch").start()

    def _fetch_worker(self, cmd: Command) -> None:
        assert isinstance(cmd.args, LoadShowArgs)
        try:
            result = _Fetched(cmd, self.fetch(cmd.args.url), None)
        except (OSError, ValueError) as exc:
            result = _Fetched(cmd, None, f"fetching {cmd.args.url} failed: {exc}")
        with self._lock:
            self._fetched.append(result)

    def _finish_fetches(self, now: GpsSeconds) -> None:
        with self._lock:
            done, self._fetched = self._fetched, []
        for f in done:
            assert isinstance(f.cmd.args, LoadShowArgs)
            if f.raw is None:
                self._emit(self.agent.fail_load(f.cmd, now, f.error or "fetch failed"))
                continue
            ack = self.agent.load_show(f.raw, f.cmd.args.content_hash, now, f.cmd)
            if ack is not None:
                self._emit(ack)
            if self.agent.player is not None and self.agent.player.content_hash == f.cmd.args.content_hash:
                self._store(f.cmd.args.content_hash, f.raw)

    def _cached(self, content_hash: str) -> bytes | None:
        if self.show_dir is None:
            return None
        path = self.show_dir / f"{content_hash}.wowshow"
        return path.read_bytes() if path.exists() else None

    def _store(self, content_hash: str, raw: bytes) -> None:
        if self.show_dir is None:
            return
        self.show_dir.mkdir(parents=True, exist_ok=True)
        tmp = self.show_dir / f".{content_hash}.part"
        tmp.write_bytes(raw)
        tmp.replace(self.show_dir / f"{content_hash}.wowshow")  # atomic: never a half-written show on disk
