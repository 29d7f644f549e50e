"""An asyncio-facing MQTT v5 client on paho-mqtt 2.x.

paho runs its network loop in a thread and reconnects with exponential backoff. Received messages cross into
the event loop through a bounded queue (a full queue drops and counts, never blocks the network thread).
Each route binds a topic filter to a pydantic model and an async handler; payloads that fail to parse are
logged, counted in ``wow_mqtt_malformed_total`` and dropped.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import socket
import threading
import time
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar
from urllib.parse import unquote, urlsplit

import paho.mqtt.client as paho
from paho.mqtt.enums import CallbackAPIVersion
from paho.mqtt.packettypes import PacketTypes
from paho.mqtt.properties import Properties
from paho.mqtt.subscribeoptions import SubscribeOptions
from pydantic import BaseModel, ValidationError
from wow_proto.topics import TopicError, TopicSpec, matches, spec_of

from wow_kit.metrics import Metrics
from wow_kit.mqtt_bulk import BatchRoute, BulkSubscriber, Parsed, log_malformed

log = logging.getLogger(__name__)
M = TypeVar("M", bound=BaseModel)
STOP_STEP_S = 5.0
"""Longest wait for each step of stop() [s]: a wedged socket or a handler that swallows its cancellation
must not hold a service's shutdown; the step that overran is logged and left behind."""


class MqttError(Exception):
    """Base of the MQTT error tree."""


class MqttConnectError(MqttError):
    """The broker refused the connection, or it did not come up in time."""


class MqttPublishError(MqttError):
    """A publish could not be queued."""


@dataclass(frozen=True, slots=True)
class BrokerAddress:
    host: str
    port: int
    username: str | None = None
    password: str | None = None

    @classmethod
    def parse(cls, url: str) -> BrokerAddress:
        parts = urlsplit(url)
        if parts.scheme not in ("mqtt", "tcp"):
            raise ValueError(f"broker URL must be mqtt://host:port, got {url!r}")
        if not parts.hostname:
            raise ValueError(f"broker URL has no host: {url!r}")
        user = unquote(parts.username) if parts.username else None
        pwd = unquote(parts.password) if parts.password else None
        return cls(parts.hostname, parts.port or 1883, user, pwd)


@dataclass(frozen=True, slots=True)
class Received:
    topic: str
    payload: bytes
    qos: int
    retain: bool
    received_monotonic_s: float


@dataclass(frozen=True, slots=True)
class Will:
    topic: str
    message: BaseModel
    qos: int = 1
    retain: bool = True


@dataclass(slots=True)
class Route(Generic[M]):
    topic_filter: str
    model: type[M]
    handler: Callable[[str, M], Awaitable[None]]
    name: str
    qos: int = 1


@dataclass(slots=True)
class _Stats:
    received: int = 0
    malformed: int = 0
    dropped: int = 0
    connects: int = 0
    last_error: str | None = None
    extra: dict[str, int] = field(default_factory=dict)


def expiry_properties(spec: TopicSpec) -> Properties | None:
    if spec.message_expiry_s is None:
        return None
    props = Properties(PacketTypes.PUBLISH)  # type: ignore[no-untyped-call]
    props.MessageExpiryInterval = spec.message_expiry_s
    return props


class MqttClient:
    def __init__(
        self,
        url: str,
        *,
        client_id: str,
        metrics: Metrics,
        username: str | None = None,
        password: str | None = None,
        will: Will | None = None,
        queue_size: int = 10_000,
        keepalive_s: int = 15,
        monotonic: Callable[[], float] = time.monotonic,
    ) -> None:
        self.address = BrokerAddress.parse(url)
        self.metrics = metrics
        self.stats = _Stats()
        self._monotonic = monotonic
        self._routes: list[Route[Any]] = []
        self._bulk: BulkSubscriber | None = None
        self._bulk_args = (client_id, username, password, keepalive_s)
        self._queue: asyncio.Queue[Received] = asyncio.Queue(maxsize=queue_size)
        self._loop: asyncio.AbstractEventLoop | None = None
        self._dispatcher: asyncio.Task[None] | None = None
        self._stopping = False
        self._connected = asyncio.Event()
        self._keepalive = keepalive_s
        self._client = paho.Client(CallbackAPIVersion.VERSION2, client_id=client_id, protocol=paho.MQTTv5)
        self._client.reconnect_delay_set(min_delay=1, max_delay=30)
        self._client.max_queued_messages_set(10_000)
        user = username or self.address.username
        if user:
            self._client.username_pw_set(user, password or self.address.password)
        if will is not None:
            self._client.will_set(will.topic, will.message.model_dump_json(), will.qos, will.retain)
        self._client.on_connect = self._on_connect
        self._client.on_disconnect = self._on_disconnect
        self._client.on_message = self._on_message

    # ---- lifecycle ---------------------------------------------------------------------------------
    async def start(self) -> None:
        """Begin connecting in the background; reconnects forever until stop()."""
        self._loop = asyncio.get_running_loop()
        self._stopping = False
        self._dispatcher = asyncio.create_task(self._dispatch_forever(), name="mqtt-dispatch")
        if self._bulk is not None:
            await self._bulk.start()
        self._client.connect_async(self.address.host, self.address.port, keepalive=self._keepalive)
        self._client.loop_start()

    async def wait_connected(self, timeout_s: float = 10.0) -> None:
        try:
            await asyncio.wait_for(self._connected.wait(), timeout_s)
        except TimeoutError as exc:
            raise MqttConnectError(
                f"no connection to {self.address.host}:{self.address.port} in {timeout_s} s "
                f"({self.stats.last_error or 'no answer'})"
            ) from exc

    async def stop(self, step_s: float = STOP_STEP_S) -> None:
        """Disconnect, end the network thread and the dispatcher. Each step waits at most step_s."""
        self._stopping = True
        self._client.disconnect()
        await _bounded("mqtt network thread", _in_daemon_thread(self._client.loop_stop), step_s)
        if self._bulk is not None:
            await _bounded("bulk subscriber", self._bulk.stop(), step_s)
        if self._dispatcher is not None:
            await _cancel(self._dispatcher, "mqtt dispatcher", step_s)
        self._connected.clear()

    @property
    def connected(self) -> bool:
        return self._connected.is_set()

    # ---- routing -----------------------------------------------------------------------------------
    def route(
        self,
        topic_filter: str,
        model: type[M],
        handler: Callable[[str, M], Awaitable[None]],
        *,
        name: str | None = None,
        qos: int = 1,
    ) -> Route[M]:
        """Bind a filter to a model and handler. Subscribes now if connected, and on every reconnect."""
        route = Route(topic_filter, model, handler, name or topic_filter, qos)
        self._routes.append(route)
        if self.connected:
            self._client.subscribe([(topic_filter, SubscribeOptions(qos=qos))])
        return route

    def route_batch(
        self,
        topic_filter: str,
        model: type[M],
        handler: Callable[[list[Parsed[M]]], Awaitable[None]],
        *,
        name: str,
        qos: int = 0,
        max_batch: int = 5000,
    ) -> BatchRoute[M]:
        """Like route, for thousands of messages a second (see ``mqtt_bulk``): register before start().

        The handler gets everything that arrived meanwhile, up to max_batch at a time, validated."""
        if self._bulk is None:
            client_id, username, password, keepalive_s = self._bulk_args
            user = username or self.address.username
            self._bulk = BulkSubscriber(
                self.address.host,
                self.address.port,
                client_id=f"{client_id}-bulk",
                metrics=self.metrics,
                username=user,
                password=(password or self.address.password) if user else None,
                keepalive_s=keepalive_s,
            )
        route = BatchRoute(topic_filter, model, handler, name, qos, max_batch)
        self._bulk.route(route)
        return route

    def unroute(self, route: Route[Any]) -> None:
        self._routes.remove(route)
        if self.connected and not any(r.topic_filter == route.topic_filter for r in self._routes):
            self._client.unsubscribe(route.topic_filter)

    # ---- publishing --------------------------------------------------------------------------------
    def publish(self, topic: str, message: BaseModel, *, spec: TopicSpec | None = None) -> None:
        """Publish with the QoS, retain flag and expiry the topic tree prescribes."""
        spec = spec or spec_of(topic)
        if not isinstance(message, spec.payload):
            raise MqttPublishError(f"{topic} carries {spec.payload.__name__}, not {type(message).__name__}")
        info = self._client.publish(
            topic,
            message.model_dump_json(),
            qos=spec.qos,
            retain=spec.retain,
            properties=expiry_properties(spec),
        )
        if info.rc not in (paho.MQTT_ERR_SUCCESS, paho.MQTT_ERR_NO_CONN):
            raise MqttPublishError(f"publish to {topic} failed: {paho.error_string(info.rc)}")
        self.metrics.mqtt_published.labels(spec.kind.value).inc()

    async def publish_confirmed(
        self, topic: str, message: BaseModel, *, timeout_s: float, expiry_s: int | None = None
    ) -> bool:
        """Publish (QoS ≥ 1) and wait up to timeout_s for the broker's acknowledgement (PUBACK). False when
        it did not come: the broker is down or hung, and the message may still go out later, which is why
        expiry_s (MQTT message expiry, counted from when the broker gets it) should bound its life."""
        spec = spec_of(topic)
        if not isinstance(message, spec.payload) or spec.qos < 1:
            raise MqttPublishError(f"{topic}: confirmed publishing needs its payload at QoS 1 or 2")
        props = expiry_properties(spec)
        if expiry_s is not None:
            props = Properties(PacketTypes.PUBLISH)  # type: ignore[no-untyped-call]
            props.MessageExpiryInterval = max(1, int(expiry_s))
        info = self._client.publish(
            topic, message.model_dump_json(), qos=spec.qos, retain=spec.retain, properties=props
        )
        if info.rc not in (paho.MQTT_ERR_SUCCESS, paho.MQTT_ERR_NO_CONN):
            raise MqttPublishError(f"publish to {topic} failed: {paho.error_string(info.rc)}")
        self.metrics.mqtt_published.labels(spec.kind.value).inc()
        deadline = self._monotonic() + timeout_s
        while not info.is_published():  # polled: the PUBACK flag is set by paho's own thread
            if self._monotonic() >= deadline:
                return False
            await asyncio.sleep(0.002)
        return True

    def publish_raw(self, topic: str, payload: bytes, *, qos: int = 0, retain: bool = False) -> None:
        """For tests and tools that must send bytes the models would refuse."""
        self._client.publish(topic, payload, qos=qos, retain=retain)

    # ---- paho thread callbacks ---------------------------------------------------------------------
    def _on_connect(self, client: paho.Client, _u: Any, _f: Any, reason: Any, _p: Any) -> None:
        if reason.is_failure:
            self.stats.last_error = str(reason)
            log.warning("mqtt connect refused", extra={"reason": str(reason)})
            return
        self.stats.connects += 1
        sock = client.socket()
        if isinstance(sock, socket.socket):  # paho leaves Nagle on: commands would wait ~40 ms for an ACK
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        filters = {r.topic_filter: r.qos for r in self._routes}
        if filters:
            client.subscribe([(f, SubscribeOptions(qos=q)) for f, q in filters.items()])
        self.metrics.mqtt_connected.set(1)
        self._call_in_loop(self._connected.set)
        log.info("mqtt connected", extra={"broker": f"{self.address.host}:{self.address.port}"})

    def _on_disconnect(self, _c: paho.Client, _u: Any, _f: Any, reason: Any, _p: Any) -> None:
        self.metrics.mqtt_connected.set(0)
        self.stats.last_error = str(reason)
        self._call_in_loop(self._connected.clear)
        log.warning("mqtt disconnected", extra={"reason": str(reason)})

    def _on_message(self, _c: paho.Client, _u: Any, msg: paho.MQTTMessage) -> None:
        item = Received(msg.topic, bytes(msg.payload), msg.qos, bool(msg.retain), self._monotonic())
        self._call_in_loop(self._offer, item)

    def _call_in_loop(self, fn: Callable[..., None], *args: Any) -> None:
        loop = self._loop
        if loop is not None and not loop.is_closed():
            # RuntimeError: the loop is closing during shutdown, so there is nothing left to deliver to.
            with contextlib.suppress(RuntimeError):
                loop.call_soon_threadsafe(fn, *args)

    def _offer(self, item: Received) -> None:
        try:
            self._queue.put_nowait(item)
        except asyncio.QueueFull:
            self.stats.dropped += 1
            self.metrics.mqtt_dropped.inc()

    # ---- dispatch ----------------------------------------------------------------------------------
    async def _dispatch_forever(self) -> None:
        # The flag as well as the cancel: a handler deep in a client library may absorb the cancellation.
        while not self._stopping:
            item = await self._queue.get()
            await self.dispatch(item)

    async def dispatch(self, item: Received) -> None:
        """Deliver one message to every matching route. Public so tests can feed handlers directly."""
        for route in [r for r in self._routes if matches(r.topic_filter, item.topic)]:
            await self._deliver(route, item)

    async def _deliver(self, route: Route[Any], item: Received) -> None:
        self.stats.received += 1
        self.metrics.mqtt_received.labels(route.name).inc()
        try:
            message = route.model.model_validate_json(item.payload)
        except (ValidationError, ValueError) as exc:
            self._malformed(route, item, str(exc).splitlines()[0])
            return
        try:
            await route.handler(item.topic, message)
        except TopicError as exc:
            self._malformed(route, item, str(exc))
        except Exception:
            self.metrics.mqtt_handler_errors.labels(route.name).inc()
            log.exception("mqtt handler failed", extra={"topic": item.topic, "route": route.name})

    def count_malformed(self, route_name: str, topic: str, why: str) -> None:
        """For a handler that finds a message wrong beyond its schema (a topic that lies, say)."""
        self.stats.malformed += 1
        log_malformed(self.metrics, route_name, topic, why)

    def _malformed(self, route: Route[Any], item: Received, why: str) -> None:
        self.count_malformed(route.name, item.topic, why)


async def _in_daemon_thread(fn: Callable[[], object]) -> None:
    """fn in a daemon thread of its own: not the loop's executor, which a shutting-down loop joins, so a
    call that never returns cannot hold the process either."""
    loop = asyncio.get_running_loop()
    done: asyncio.Future[None] = loop.create_future()

    def finish() -> None:
        if not done.done():  # wait_for gave up and cancelled it
            done.set_result(None)

    def run() -> None:
        try:
            fn()
        finally:
            with contextlib.suppress(RuntimeError):  # the loop closed first: nobody is waiting
                loop.call_soon_threadsafe(finish)

    threading.Thread(target=run, name="mqtt-stop", daemon=True).start()
    await done


async def _bounded(what: str, step: Awaitable[None], timeout_s: float) -> None:
    try:
        await asyncio.wait_for(step, timeout_s)
    except TimeoutError:
        log.error("mqtt stop: %s did not finish in %.1f s; left behind", what, timeout_s)


async def _cancel(task: asyncio.Task[None], what: str, timeout_s: float) -> None:
    """Cancel until the task ends (a swallowed cancellation is repeated), for at most timeout_s."""
    deadline = time.monotonic() + timeout_s
    while not task.done():
        left = deadline - time.monotonic()
        if left <= 0:
            log.error("mqtt stop: %s did not end in %.1f s; left behind", what, timeout_s)
            return
        task.cancel()
        await asyncio.wait({task}, timeout=min(left, 0.5))
    with contextlib.suppress(asyncio.CancelledError, Exception):
        task.result()


__all__ = [
    "BatchRoute",
    "BrokerAddress",
    "MqttClient",
    "MqttConnectError",
    "MqttError",
    "MqttPublishError",
    "Parsed",
    "Received",
    "Route",
    "Will",
]
