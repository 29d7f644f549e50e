"""The agent over a real Mosquitto (the deploy ACL, vessel credentials) through the LTE emulator.

An operator client sends signed commands and reads acks, status and telemetry; the show is fetched over
HTTP. Then a three-minute blackout in the middle of a show: the boat keeps performing within spec, drops
its telemetry instead of queueing it, the broker announces it offline, and it comes back by itself.
"""

from __future__ import annotations

import http.server
import math
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
from wow_proto import topics
from wow_proto.commands import Ack, AckResult, ArmArgs, CommandArgs, LoadShowArgs, StartAtArgs
from wow_proto.telemetry import Telemetry, VesselMode, VesselStatus
from wow_vessel.link import LinkConfig, VesselLink
from wow_vessel.runtime import http_fetch
from wow_vessel.sim import testshow
from wow_vessel.sim.lte import LteEmulator, LteProfile, LteThread

from tests.support.brokers import PASSWORD, PrivateMosquitto
from tests.support.mqtt import TestClient
from tests.support.shows import line_show
from tests.support.solo import Solo


@contextmanager
def _serve(raw: bytes) -> Iterator[str]:
    class Handler(http.server.BaseHTTPRequestHandler):
        def do_GET(self) -> None:
            self.send_response(200)
            self.send_header("Content-Length", str(len(raw)))
            self.end_headers()
            self.wfile.write(raw)

        def log_message(self, *args: object) -> None:
            pass

    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    try:
        yield f"http://127.0.0.1:{srv.server_address[1]}/shows/test"
    finally:
        srv.shutdown()
        srv.server_close()


class _Operator:
    def __init__(self, broker: PrivateMosquitto, solo: Solo) -> None:
        self.client = TestClient(broker.url("operator"))
        self.client.subscribe("wow/v1/vessels/vessel-01/#", qos=1)
        self.solo = solo
        self.seen: list[tuple[str, bytes]] = []
        solo.cmdr.lifetime_s = 120.0  # the boat's clock may run ahead of the wall in SITL

    def send(self, args: CommandArgs) -> None:
        cmd = self.solo.cmdr.make(args, self.solo.now, "vessel-01")
        self.client.publish(topics.cmd("vessel-01"), cmd.to_json_bytes())

    def ack(self, kind: str, timeout_s: float = 10.0, *, final: bool = True) -> Ack:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            msg = self.client.expect(deadline - time.monotonic())
            self.seen.append((msg.topic, msg.payload))
            if msg.topic.endswith("/ack"):
                ack = Ack.model_validate_json(msg.payload)
                if ack.kind.value == kind and (not final or ack.result is not AckResult.ACCEPTED):
                    return ack
        raise TimeoutError(f"no final ack for {kind}")

    def drain(self) -> list[tuple[str, bytes]]:
        """Everything received so far, in order (including what ack() looked through)."""
        out, self.seen = self.seen, []
        while not self.client.messages.empty():
            m = self.client.messages.get_nowait()
            out.append((m.topic, m.payload))
        return out


def _link(broker: PrivateMosquitto, lte: LteEmulator) -> VesselLink:
    url = f"mqtt://127.0.0.1:{lte.port}"
    return VesselLink(LinkConfig(url, "vessel-01", username="vessel-01", password=PASSWORD, keepalive_s=2))


def _run_in_thread(solo: Solo) -> tuple[threading.Event, threading.Thread]:
    stop = threading.Event()
    thread = threading.Thread(target=solo.runtime.run, args=(stop,), daemon=True)
    thread.start()
    return stop, thread


def _start_over_mqtt(op: _Operator, solo: Solo, url: str, lead_s: float) -> float:
    h = solo.show.header.content_hash
    op.send(LoadShowArgs(show_id=solo.show.header.show_id, content_hash=h, url=url))
    loaded = op.ack("load_show")
    assert loaded.result is AckResult.COMPLETED and loaded.show_hash == h
    deadline = time.monotonic() + 30
    while not solo.agent.nav.ready and time.monotonic() < deadline:
        time.sleep(0.1)
    op.send(ArmArgs(content_hash=h))
    assert op.ack("arm").result is AckResult.COMPLETED
    start = float(solo.now) + lead_s
    op.send(StartAtArgs(start_gps_time_s=start))
    assert op.ack("start_at", final=False).result is AckResult.ACCEPTED
    return start


def test_a_single_agent_performs_a_show_over_a_real_broker(private_mosquitto: PrivateMosquitto) -> None:
    raw = line_show(duration_s=12.0)
    profile = LteProfile(latency_min_s=0.04, latency_max_s=0.125)  # 80–250 ms round trip
    with (
        _serve(raw) as url,
        LteThread(LteEmulator(("127.0.0.1", private_mosquitto.fleet_port), profile)) as lte,
    ):
        link = _link(private_mosquitto, lte)
        solo = Solo(raw, link=link)
        solo.runtime.fetch = http_fetch
        source = solo.runtime.sensors
        assert hasattr(source, "set_speed")
        source.set_speed(2.0)
        link.start()
        assert link.wait_connected(10)
        op = _Operator(private_mosquitto, solo)
        stop, thread = _run_in_thread(solo)
        try:
            solo.start_gps = _start_over_mqtt(op, solo, url, lead_s=3.0)
            deadline = time.monotonic() + 30
            while solo.agent.mode is not VesselMode.FINISHED and time.monotonic() < deadline:
                time.sleep(0.2)
        finally:
            stop.set()
            thread.join(10)
            link.stop()
        assert solo.agent.mode is VesselMode.FINISHED
        seen = op.drain()
        samples = [Telemetry.model_validate_json(p) for t, p in seen if t.endswith("/telemetry")]
        running = [s for s in samples if s.mode is VesselMode.RUNNING]
        assert len(running) > 40 and all(s.show_time_s is not None for s in running)
        assert running[-1].lights.internal.r == 255 and running[-1].jet.on
        statuses = [VesselStatus.model_validate_json(p) for t, p in seen if t.endswith("/status")]
        assert statuses[-1].availability == "offline"  # said goodbye on stop
        assert {s.mode for s in statuses} >= {VesselMode.ARMED, VesselMode.RUNNING, VesselMode.FINISHED}
        op.client.close()


def test_three_minute_blackout_mid_show_keeps_performing(private_mosquitto: PrivateMosquitto) -> None:
    raw = testshow.build(1)
    solo = Solo(raw, scenario="lake-moderate", start=(4.0, 0.0, 2.0))
    lead_s = 2.0
    # The blackout is scheduled on the boat's simulated clock: 30 s to 210 s of show time.
    window: list[tuple[float, float]] = [(1e9, 1e9)]
    profile = LteProfile(latency_min_s=0.04, latency_max_s=0.125, blackouts=())
    emulator = LteEmulator(("127.0.0.1", private_mosquitto.fleet_port), profile, clock=lambda: solo.fleet.t_s)
    with _serve(raw) as url, LteThread(emulator) as lte:
        link = _link(private_mosquitto, lte)
        solo.runtime.link = link
        solo.runtime.fetch = http_fetch
        source = solo.runtime.sensors
        assert hasattr(source, "set_speed")
        source.set_speed(2.0)
        link.start()
        assert link.wait_connected(10)
        op = _Operator(private_mosquitto, solo)
        stop, thread = _run_in_thread(solo)
        errors: list[tuple[float, float]] = []
        try:
            solo.start_gps = _start_over_mqtt(op, solo, url, lead_s)
            t_start = solo.start_gps - float(solo.now) + solo.fleet.t_s
            window[0] = (t_start + 30.0, t_start + 210.0)
            emulator.profile = LteProfile(latency_min_s=0.04, latency_max_s=0.125, blackouts=tuple(window))
            source.set_speed(0)  # flat out from here: three minutes of show in seconds
            while solo.fleet.t_s < t_start + 240.0:
                time.sleep(0.05)
                if window[0][0] + 1 < solo.fleet.t_s < window[0][1]:
                    errors.append(solo.error_now())
            source.set_speed(2.0)
            assert link.wait_connected(20), "the link never came back"
            time.sleep(1.0)
        finally:
            stop.set()
            thread.join(10)
        seen = op.drain()
        link.stop()
        op.client.close()
    assert solo.agent.mode is VesselMode.RUNNING
    assert len(errors) > 20
    pos, head = np.array(errors).T
    assert math.sqrt(np.mean(pos**2)) < 0.03 and math.degrees(math.sqrt(np.mean(head**2))) < 1.5
    assert emulator.cuts >= 1 and link.reconnects >= 1 and link.dropped > 100
    statuses = [VesselStatus.model_validate_json(p) for t, p in seen if t.endswith("/status")]
    # The broker announced it offline (last will) when the link died, and it said online once back.
    assert [s.availability for s in statuses][-2:] == ["offline", "online"]
