"""The vessel's MQTT link (paho-mqtt 2, MQTT v5): what goes to shore and what comes back.

Out: telemetry at 10 Hz with QoS 0 (dropped, and counted, whenever the link is down: a stale sample is
worthless and must never pile up), the retained status with the offline form as last will, and acks with
QoS 1 (kept in a small bounded buffer across an outage, since the operator waits for them).
In: the vessel's own cmd topic, the fleet cmd topic and RTK corrections. Payloads are validated against
proto; anything malformed is logged, counted and dropped. Valid messages wait in a bounded inbox for the
agent's loop, which is the only place they are acted on.
Reconnection is paho's, with exponential backoff.
"""

from __future__ import annotations

import logging
import queue
import socket
import threading
from collections import deque
from dataclasses import dataclass
from urllib.parse import urlsplit

import paho.mqtt.client as mqtt
from paho.mqtt.enums import CallbackAPIVersion
from paho.mqtt.packettypes import PacketTypes
from paho.mqtt.properties import Properties
from paho.mqtt.reasoncodes import ReasonCode
from pydantic import BaseModel, ValidationError
from wow_proto import topics
from wow_proto.commands import Ack, Command
from wow_proto.rtk import RtkCorrection
from wow_proto.telemetry import LinkStats, Telemetry, VesselStatus

log = logging.getLogger("wow_vessel.link")
INBOX_SIZE = 256
ACK_BUFFER = 64
SESSION_EXPIRY_S = 600


@dataclass(frozen=True)
class LinkConfig:
    broker_url: str
    """mqtt://[user:password@]host[:port]"""
    vessel_id: str
    username: str | None = None
    password: str | None = None
    keepalive_s: int = 5
    reconnect_min_s: float = 0.5
    reconnect_max_s: float = 8.0
    client_id: str | None = None
    """MQTT client id; by default vessel-<id>, stable so the broker keeps the session across reconnects."""


@dataclass(frozen=True)
class Inbound:
    command: Command | None = None
    rtk: RtkCorrection | None = None


def _broker(url: str) -> tuple[str, int, str | None, str | None]:
    parts = urlsplit(url if "://" in url else f"mqtt://{url}")
    if parts.scheme not in ("mqtt", "tcp") or not parts.hostname:
        raise ValueError(f"broker URL must look like mqtt://host:port, not {url!r}")
    return parts.hostname, parts.port or 1883, parts.username, parts.password


class VesselLink:
    def __init__(self, cfg: LinkConfig) -> None:
        self.cfg = cfg
        host, port, user, password = _broker(cfg.broker_url)
        self._host, self._port = host, port
        self.inbox: queue.Queue[Inbound] = queue.Queue(maxsize=INBOX_SIZE)
        self.tx = self.rx = self.dropped = self.malformed = self.reconnects = 0
        self._connected = threading.Event()
        self._acks: deque[Ack] = deque(maxlen=ACK_BUFFER)
        self._lock = threading.Lock()
        self._ever_connected = False
        self.status_payload: VesselStatus | None = None
        vid = cfg.vessel_id
        self._topics = {
            "telemetry": topics.telemetry(vid),
            "status": topics.status(vid),
            "ack": topics.ack(vid),
            "cmd": topics.cmd(vid),
            "fleet": topics.fleet_cmd(),
            "rtk": topics.rtk(),
        }
        c = mqtt.Client(
            CallbackAPIVersion.VERSION2, client_id=cfg.client_id or f"vessel-{vid}", protocol=mqtt.MQTTv5
        )
        if cfg.username or user:
            c.username_pw_set(cfg.username or user, cfg.password or password)
        offline = VesselStatus.offline(vid).to_json_bytes()
        c.will_set(self._topics["status"], offline, qos=1, retain=True)
        c.reconnect_delay_set(
            min_delay=max(1, round(cfg.reconnect_min_s)), max_delay=round(cfg.reconnect_max_s)
        )
        c.max_queued_messages_set(ACK_BUFFER)
        c.on_connect = self._on_connect
        c.on_disconnect = self._on_disconnect
        c.on_message = self._on_message
        c.on_subscribe = self._on_subscribe
        self._client = c

    # ---- lifecycle ---------------------------------------------------------------------------------
    def start(self) -> None:
        # A persistent session: the broker keeps the subscriptions and queues QoS 1 commands through a
        # short outage (each still carries its own expiry, which the broker and the gate both honour).
        props = Properties(PacketTypes.CONNECT)  # type: ignore[no-untyped-call]
        props.SessionExpiryInterval = SESSION_EXPIRY_S
        self._client.connect_async(
            self._host, self._port, keepalive=self.cfg.keepalive_s, clean_start=False, properties=props
        )
        self._client.loop_start()

    def stop(self) -> None:
        """Say goodbye properly: a clean disconnect does not fire the last will, so publish offline first."""
        if self._connected.is_set():
            info = self._publish("status", VesselStatus.offline(self.cfg.vessel_id))
            if info is not None:
                info.wait_for_publish(timeout=1.0)
        self._client.disconnect()
        self._client.loop_stop()

    @property
    def connected(self) -> bool:
        return self._connected.is_set()

    def wait_connected(self, timeout_s: float) -> bool:
        return self._connected.wait(timeout_s)

    # ---- outbound ----------------------------------------------------------------------------------
    def telemetry(self, sample: Telemetry) -> bool:
        """Publish one sample if the link is up; otherwise drop it (and count it)."""
        if not self._connected.is_set():
            self.dropped += 1
            return False
        return self._publish("telemetry", sample) is not None

    def status(self, status: VesselStatus) -> None:
        self.status_payload = status
        if self._connected.is_set():
            self._publish("status", status)

    def ack(self, ack: Ack) -> None:
        with self._lock:
            self._acks.append(ack)
        if self._connected.is_set():
            self._flush_acks()

    def stats(self, rtt_ms: float | None = None) -> LinkStats:
        return LinkStats(
            rtt_ms=rtt_ms,
            tx_msgs=self.tx,
            rx_msgs=self.rx,
            dropped_msgs=self.dropped,
            reconnects=self.reconnects,
        )

    def _flush_acks(self) -> None:
        with self._lock:
            pending, self._acks = list(self._acks), deque(maxlen=ACK_BUFFER)
        for a in pending:
            self._publish("ack", a)

    def _publish(self, name: str, model: BaseModel) -> mqtt.MQTTMessageInfo | None:
        topic = self._topics[name]
        spec = topics.spec_of(topic)
        props = None
        if spec.message_expiry_s is not None:
            props = Properties(PacketTypes.PUBLISH)  # type: ignore[no-untyped-call]
            props.MessageExpiryInterval = spec.message_expiry_s
        info = self._client.publish(
            topic, model.model_dump_json().encode(), qos=spec.qos, retain=spec.retain, properties=props
        )
        if info.rc != mqtt.MQTT_ERR_SUCCESS:
            self.dropped += 1
            return None
        self.tx += 1
        return info

    # ---- paho callbacks (network thread) -----------------------------------------------------------
    def _on_connect(
        self, client: mqtt.Client, userdata: object, flags: object, rc: object, props: object
    ) -> None:
        if getattr(rc, "is_failure", False):
            log.warning("broker refused the connection: %s", rc)
            return
        _no_delay(client)
        if self._ever_connected:
            self.reconnects += 1
        self._ever_connected = True
        client.subscribe([(self._topics["cmd"], 1), (self._topics["fleet"], 1), (self._topics["rtk"], 0)])

    def _on_subscribe(
        self, client: mqtt.Client, userdata: object, mid: int, codes: list[ReasonCode], props: Properties
    ) -> None:
        # Up only once the broker has the subscriptions: a command sent before that would be lost.
        refused = [c for c in codes if getattr(c, "is_failure", False)]
        if refused:
            log.error("broker refused subscriptions: %s", refused)
        self._connected.set()
        if self.status_payload is not None:
            self._publish("status", self.status_payload)
        self._flush_acks()
        log.info("link up to %s:%s", self._host, self._port)

    def _on_disconnect(
        self, client: mqtt.Client, userdata: object, flags: object, rc: object, props: object
    ) -> None:
        self._connected.clear()
        log.warning("link down (%s); paho reconnects with backoff", rc)

    def _on_message(self, client: mqtt.Client, userdata: object, msg: mqtt.MQTTMessage) -> None:
        self.rx += 1
        try:
            item = self._parse(msg.topic, bytes(msg.payload))
        except (ValidationError, ValueError) as exc:
            self.malformed += 1
            log.warning("dropped malformed message on %s: %s", msg.topic, str(exc).splitlines()[0])
            return
        try:
            self.inbox.put_nowait(item)
        except queue.Full:
            self.dropped += 1
            log.warning("inbox full: dropped a message on %s", msg.topic)

    def _parse(self, topic: str, payload: bytes) -> Inbound:
        if topic == self._topics["rtk"]:
            return Inbound(rtk=RtkCorrection.model_validate_json(payload))
        return Inbound(command=Command.model_validate_json(payload))


def _no_delay(client: mqtt.Client) -> None:
    """An ack is one small packet right after a telemetry sample: with Nagle it waits for the broker's
    delayed ACK, about 40 ms. paho leaves Nagle on, so switch it off on every new socket."""
    sock = client.socket()
    if isinstance(sock, socket.socket):
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
