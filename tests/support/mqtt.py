"""A small blocking paho client for tests: connect, subscribe, collect, publish."""

from __future__ import annotations

import queue
import threading
import uuid
from dataclasses import dataclass
from typing import Any

import paho.mqtt.client as paho
from paho.mqtt.enums import CallbackAPIVersion
from wow_kit.mqtt import BrokerAddress


@dataclass(frozen=True)
class Msg:
    topic: str
    payload: bytes
    retain: bool


class TestClient:
    __test__ = False  # not a pytest class

    def __init__(
        self,
        url: str,
        *,
        will: tuple[str, bytes] | None = None,
        client_id: str | None = None,
        clean_start: bool = True,
    ) -> None:
        addr = BrokerAddress.parse(url)
        self.messages: queue.Queue[Msg] = queue.Queue()
        self._connected = threading.Event()
        self.disconnected = threading.Event()
        self.connect_reason: Any = None
        self.client = paho.Client(
            CallbackAPIVersion.VERSION2,
            client_id=client_id or f"t-{uuid.uuid4().hex[:8]}",
            protocol=paho.MQTTv5,
        )
        if addr.username:
            self.client.username_pw_set(addr.username, addr.password)
        if will:
            self.client.will_set(will[0], will[1], qos=1, retain=True)
        self.client.on_connect = self._on_connect
        self.client.on_disconnect = lambda *_a: self.disconnected.set()
        self.client.on_message = lambda _c, _u, m: self.messages.put(
            Msg(m.topic, bytes(m.payload), bool(m.retain))
        )
        self.client.connect(addr.host, addr.port, keepalive=5, clean_start=clean_start)
        self.client.loop_start()
        if not self._connected.wait(5):
            raise TimeoutError("test client did not connect")

    def _on_connect(self, _c: Any, _u: Any, _f: Any, reason: Any, _p: Any) -> None:
        self.connect_reason = reason
        self._connected.set()

    def subscribe(self, topic_filter: str, qos: int = 1) -> list[Any]:
        granted: queue.Queue[list[Any]] = queue.Queue()
        self.client.on_subscribe = lambda _c, _u, _m, codes, _p: granted.put(list(codes))
        self.client.subscribe(topic_filter, qos)
        return granted.get(timeout=5)

    def publish(self, topic: str, payload: bytes | str, qos: int = 1, retain: bool = False) -> None:
        self.client.publish(topic, payload, qos=qos, retain=retain).wait_for_publish(5)

    def expect(self, timeout_s: float = 5.0) -> Msg:
        return self.messages.get(timeout=timeout_s)

    def nothing_within(self, timeout_s: float) -> bool:
        try:
            self.messages.get(timeout=timeout_s)
        except queue.Empty:
            return True
        return False

    def close(self) -> None:
        self.client.disconnect()
        self.client.loop_stop()
