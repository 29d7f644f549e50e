"""The shore side of a HIL run, as small as it can be: serve the show, command the boat, send corrections.

It does over MQTT and HTTP what the operator service does, for one vessel: wait until the agent reports a
converged heading, a synced clock and a fix; load the show (the agent fetches it from this process);
arm; start on GPS time after the lead asked for. Alongside, RTCM3 corrections go out once a second on the
fleet's RTK topic, so the agent's link → driver → UART path carries real frames.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import paho.mqtt.client as mqtt
from paho.mqtt.enums import CallbackAPIVersion
from pydantic import ValidationError
from wow_proto import topics
from wow_proto.commands import Ack, AckResult, ArmArgs, CommandArgs, LoadShowArgs, StartAtArgs
from wow_proto.rtk import RtkCorrection, rtcm3_frame
from wow_proto.show_sampler import Show
from wow_proto.telemetry import ClockStatus, Telemetry, VesselFault
from wow_proto.timebase import GpsSeconds

from wow_vessel.link import _broker
from wow_vessel.sim.commander import Commander

log = logging.getLogger(__name__)
READY_FAULTS = {VesselFault.HEADING_UNCONVERGED, VesselFault.GNSS_NO_FIX}


class ShowServer:
    """The show's bytes over HTTP on a free local port."""

    def __init__(self, raw: bytes) -> None:
        class Handler(BaseHTTPRequestHandler):
            def do_GET(self) -> None:
                self.send_response(200)
                self.send_header("Content-Type", "application/octet-stream")
                self.send_header("Content-Length", str(len(raw)))
                self.end_headers()
                self.wfile.write(raw)

            def log_message(self, format: str, *args: object) -> None:
                log.debug(format, *args)

        self._http = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        threading.Thread(target=self._http.serve_forever, daemon=True, name="hil-show").start()
        self.url = f"http://127.0.0.1:{self._http.server_address[1]}/show"

    def close(self) -> None:
        self._http.shutdown()


def station_1005(station_id: int, ecef_m: tuple[float, float, float]) -> bytes:
    """An RTCM3 1005 (base station ARP) frame: the message a base sends every few seconds."""
    bits = f"{1005:012b}{station_id:012b}{0:06b}1000"
    x, y, z = (round(v * 10000) & (2**38 - 1) for v in ecef_m)  # DF025-027: 0.1 mm, two's complement
    bits += f"{x:038b}00{y:038b}00{z:038b}"  # oscillator + reserved, then the quarter-cycle indicator
    bits += "0" * (-len(bits) % 8)
    payload = int(bits, 2).to_bytes(len(bits) // 8, "big")
    return rtcm3_frame(payload)


class HilShore:
    def __init__(
        self,
        broker_url: str,
        vessel_id: str,
        slot_id: str,
        show_raw: bytes,
        key: bytes,
        gps_now: Callable[[], float],
        base_ecef_m: tuple[float, float, float],
    ) -> None:
        self.vessel_id, self.slot_id, self.gps_now = vessel_id, slot_id, gps_now
        self.show = Show.from_bytes(show_raw)
        self.server = ShowServer(show_raw)
        self.cmdr = Commander(key, issuer="hil")
        self.acks: queue.Queue[Ack] = queue.Queue()
        self.latest: Telemetry | None = None
        self.faults_seen: set[str] = set()
        self._rtcm = station_1005(1, base_ecef_m)
        self._rtk_seq = 0
        host, port, user, password = _broker(broker_url)
        c = mqtt.Client(CallbackAPIVersion.VERSION2, client_id=f"hil-shore-{vessel_id}", protocol=mqtt.MQTTv5)
        if user:
            c.username_pw_set(user, password)
        c.on_connect = lambda cl, *_: cl.subscribe(
            [(topics.ack(vessel_id), 1), (topics.telemetry(vessel_id), 0)]
        )
        c.on_message = self._on_message
        c.connect_async(host, port, keepalive=10)
        self._client = c
        self._stop = threading.Event()
        self._rtk_thread = threading.Thread(target=self._rtk_loop, daemon=True, name="hil-rtk")

    def start(self) -> None:
        self._client.loop_start()
        self._rtk_thread.start()

    def _on_message(self, _c: mqtt.Client, _u: object, msg: mqtt.MQTTMessage) -> None:
        try:
            if msg.topic.endswith("/ack"):
                self.acks.put(Ack.model_validate_json(msg.payload))
            else:
                t = Telemetry.model_validate_json(msg.payload)
                self.latest = t
                self.faults_seen.update(f.value for f in t.faults)
        except ValidationError as exc:
            log.warning("hil shore: bad message on %s: %s", msg.topic, exc.error_count())

    def _rtk_loop(self) -> None:
        while not self._stop.wait(1.0):
            corr = RtkCorrection(
                seq=self._rtk_seq, gps_time_s=self.gps_now(), source="hil-base", rtcm=self._rtcm
            )
            self._rtk_seq += 1
            self._client.publish(topics.rtk(), corr.model_dump_json(), qos=0)

    def _send(self, args: CommandArgs, want: AckResult, timeout_s: float = 20.0) -> Ack:
        now = GpsSeconds(self.gps_now())
        cmd = self.cmdr.make(args, now, self.vessel_id)
        self._client.publish(topics.cmd(self.vessel_id), cmd.model_dump_json(), qos=1)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                ack = self.acks.get(timeout=0.2)
            except queue.Empty:
                continue
            if ack.command_seq != cmd.seq:
                continue
            if ack.result is want:
                return ack
            if ack.result in (AckResult.REJECTED, AckResult.FAILED):
                raise RuntimeError(f"{args.kind} {ack.result.value}: {ack.reason}")
        raise TimeoutError(f"no {want.value} ack for {args.kind} in {timeout_s:.0f} s")

    def wait_ready(self, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            t = self.latest
            if t is not None and t.clock is ClockStatus.SYNCED and not READY_FAULTS & set(t.faults):
                return
            time.sleep(0.2)
        t = self.latest
        seen = "no telemetry" if t is None else f"clock {t.clock.value}, faults {[f.value for f in t.faults]}"
        raise TimeoutError(f"the agent was not ready in {timeout_s:.0f} s ({seen})")

    def start_show(self, lead_s: float = 5.0) -> float:
        """Load, arm and start; returns the start [s; GPS time]."""
        h = self.show.header
        self._send(
            LoadShowArgs(
                show_id=h.show_id, content_hash=h.content_hash, url=self.server.url, slot_id=self.slot_id
            ),
            AckResult.COMPLETED,
        )
        self._send(ArmArgs(content_hash=h.content_hash), AckResult.COMPLETED)
        start = round(self.gps_now() + lead_s, 1)
        self._send(StartAtArgs(start_gps_time_s=start), AckResult.ACCEPTED)
        return start

    def close(self) -> None:
        self._stop.set()
        self._client.loop_stop()
        self._client.disconnect()
        self.server.close()
