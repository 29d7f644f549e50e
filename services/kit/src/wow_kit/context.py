"""What a running service holds: settings, clients, metrics and injected clocks."""

from __future__ import annotations

import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import UTC, datetime

from redis.asyncio import Redis
from wow_proto import topics
from wow_proto.events import Event, EventData

from wow_kit.metrics import Metrics
from wow_kit.mqtt import MqttClient
from wow_kit.settings import ServiceSettings


@dataclass(frozen=True, slots=True)
class Clock:
    """Injected time sources, so tests control time exactly."""

    wall_s: Callable[[], float] = time.time
    """Unix time [s]."""
    monotonic_s: Callable[[], float] = time.monotonic
    """Monotonic time [s]; only differences are meaningful."""

    def utc_now(self) -> datetime:
        return datetime.fromtimestamp(self.wall_s(), UTC)


@dataclass(slots=True)
class ServiceContext:
    settings: ServiceSettings
    metrics: Metrics
    clock: Clock = field(default_factory=Clock)
    mqtt: MqttClient | None = None
    redis: Redis | None = None
    extras: dict[str, object] = field(default_factory=dict)
    """Service-specific state created in lifespan hooks (exposed as app.state.<name>)."""
    ready_checks: dict[str, Callable[[], tuple[bool, str | None]]] = field(default_factory=dict)
    """What else /readyz waits for, by name, besides Redis and the broker: (ok, detail) now."""

    def require_redis(self) -> Redis:
        if self.redis is None:
            raise RuntimeError(f"{self.settings.service_name} needs Redis but redis_url is unset")
        return self.redis

    def publish_event(self, data: EventData) -> Event:
        """Publish a service event on wow/v1/events/{service}/{kind} (a no-op without MQTT)."""
        ev = Event.of(self.settings.service_name, uuid.uuid4().hex[:16], self.clock.utc_now(), data)
        if self.mqtt is not None:
            self.mqtt.publish(topics.event(ev.service, ev.kind), ev)
        return ev
