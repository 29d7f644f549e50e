"""High-rate subscriptions: thousands of messages a second, handed to the service in batches.

paho-mqtt parses every packet in Python on its network thread; measured here it tops out near 20,000 msg/s
per process with an empty callback (MQTT v5), which leaves nothing for the work the telemetry ingest must do
at 30,000 msg/s on two cores. gmqtt (an asyncio MQTT 5 client) parses inside the event loop's protocol and
delivers about 55,000 msg/s per process on the same machine (`bench/ingest.py`). So the one hot path, the
fleet's telemetry, subscribes through gmqtt; everything else (commands, acks, status, alerts) stays on
``MqttClient`` and paho.

Payloads are queued as they arrive and validated in batches by a consumer task; malformed ones are logged,
counted and dropped; a backlog past ``backlog`` is dropped and counted rather than eating the memory.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
from collections import deque
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from typing import Any, Generic, NamedTuple, TypeVar

from gmqtt import Client as GmqttClient
from gmqtt.mqtt.constants import MQTTv50
from pydantic import BaseModel, ValidationError
from wow_proto.topics import matches

from wow_kit.metrics import Metrics

log = logging.getLogger(__name__)
M = TypeVar("M", bound=BaseModel)
RETRY_S = 1.0


class Parsed(NamedTuple, Generic[M]):
    """One message of a batch: where it came from, its bytes as received, and the model they parse to.
    (A tuple, not a frozen dataclass: made 30,000 times a second, the frozen __init__ shows in profiles.)"""

    topic: str
    payload: bytes
    message: M


@dataclass(slots=True)
class BatchRoute(Generic[M]):
    topic_filter: str
    model: type[M]
    handler: Callable[[list[Parsed[M]]], Awaitable[None]]
    name: str
    qos: int = 0
    max_batch: int = 5000
    backlog: int = 200_000
    pending: deque[tuple[str, bytes]] = field(default_factory=deque)
    wake: asyncio.Event = field(default_factory=asyncio.Event)


class BulkSubscriber:
    def __init__(
        self,
        host: str,
        port: int,
        *,
        client_id: str,
        metrics: Metrics,
        username: str | None = None,
        password: str | None = None,
        keepalive_s: int = 15,
    ) -> None:
        self.host, self.port, self.metrics, self.keepalive_s = host, port, metrics, keepalive_s
        self.routes: list[BatchRoute[Any]] = []
        self.received = self.malformed = self.dropped = 0
        self._route_of: dict[str, BatchRoute[Any] | None] = {}
        self._client = GmqttClient(client_id, clean_session=True)
        if username:
            self._client.set_auth_credentials(username, password)
        self._client.on_connect = self._on_connect
        self._client.on_message = self._on_message
        self._tasks: list[asyncio.Task[None]] = []
        self.connected = asyncio.Event()

    def route(self, route: BatchRoute[Any]) -> None:
        self.routes.append(route)
        self._route_of.clear()

    async def start(self) -> None:
        self._tasks = [asyncio.create_task(self._connect_forever(), name="mqtt-bulk-connect")]
        self._tasks += [
            asyncio.create_task(self._consume(r), name=f"mqtt-bulk-{r.name}") for r in self.routes
        ]

    async def stop(self) -> None:
        for t in self._tasks:
            t.cancel()
        await asyncio.gather(*self._tasks, return_exceptions=True)
        with contextlib.suppress(Exception):
            await self._client.disconnect()

    async def _connect_forever(self) -> None:
        """Until the first connection; after it gmqtt reconnects by itself (without limit)."""
        while True:
            try:
                await self._client.connect(self.host, self.port, keepalive=self.keepalive_s, version=MQTTv50)
                return
            except Exception as exc:  # broker not there yet: try again, as paho's connect_async does
                log.warning("bulk mqtt connect failed: %s", exc)
                await asyncio.sleep(RETRY_S)

    # ---- gmqtt callbacks (in the event loop) ---------------------------------------------------------
    def _on_connect(self, client: GmqttClient, _flags: Any, _rc: Any, _props: Any) -> None:
        for r in self.routes:  # on every (re)connect: a clean session forgets subscriptions
            client.subscribe(r.topic_filter, qos=r.qos)
        self.connected.set()

    def _on_message(self, _c: GmqttClient, topic: str, payload: bytes, _qos: int, _props: Any) -> int:
        route = self._route_of.get(topic, _UNSEEN)
        if route is _UNSEEN:
            route = next((r for r in self.routes if matches(r.topic_filter, topic)), None)
            if len(self._route_of) > 100_000:  # topics are vessel-bound, but never trust a peer
                self._route_of.clear()
            self._route_of[topic] = route
        if route is None:
            return 0
        if len(route.pending) >= route.backlog:
            self.dropped += 1
            self.metrics.mqtt_dropped.inc()
            return 0
        route.pending.append((topic, payload))
        route.wake.set()
        return 0

    # ---- the consumer --------------------------------------------------------------------------------
    async def _consume(self, route: BatchRoute[Any]) -> None:
        while True:
            await route.wake.wait()
            route.wake.clear()
            while route.pending:
                raw = [route.pending.popleft() for _ in range(min(route.max_batch, len(route.pending)))]
                await self._deliver(route, raw)
                await asyncio.sleep(0)  # let REST and the other routes run between batches

    async def _deliver(self, route: BatchRoute[Any], raw: list[tuple[str, bytes]]) -> None:
        self.received += len(raw)
        self.metrics.mqtt_received.labels(route.name).inc(len(raw))
        validate = route.model.model_validate_json
        batch = []
        for topic, payload in raw:
            try:
                batch.append(Parsed(topic, payload, validate(payload)))
            except (ValidationError, ValueError) as exc:
                self.count_malformed(route.name, topic, str(exc).splitlines()[0])
        if not batch:
            return
        try:
            await route.handler(batch)
        except Exception:
            self.metrics.mqtt_handler_errors.labels(route.name).inc()
            log.exception("mqtt batch handler failed", extra={"route": route.name, "size": len(batch)})

    def count_malformed(self, route_name: str, topic: str, why: str) -> None:
        self.malformed += 1
        log_malformed(self.metrics, route_name, topic, why)


def log_malformed(metrics: Metrics, route_name: str, topic: str, why: str) -> None:
    """One place for what every MQTT path does with a payload it drops: count it and say why."""
    metrics.mqtt_malformed.labels(route_name).inc()
    log.warning("dropped malformed mqtt payload", extra={"topic": topic, "route": route_name, "why": why})


_UNSEEN: Any = object()
