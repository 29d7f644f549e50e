"""The telemetry service: MQTT in, the fleet monitor, Redis out (latest state and a short history), alerts.

Every sample updates the monitor; the latest view of each vessel goes to a Redis hash and its samples to a
ring buffer (a capped list, ``history`` samples), so the shore keeps both across a restart. Alerts (raised
and cleared) go out as events. A tick every half second notices vessels that went quiet.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
from collections.abc import AsyncIterator

import httpx
from wow_kit.context import ServiceContext
from wow_kit.problems import ProblemError
from wow_proto import topics
from wow_proto.events import Alert
from wow_proto.fleet import ActiveShow, FleetView
from wow_proto.show_sampler import Show
from wow_proto.telemetry import Telemetry, VesselStatus
from wow_proto.timebase import gps_from_unix
from wow_proto.topics import TopicKind

from wow_telemetry.monitor import FleetMonitor, MonitorConfig
from wow_telemetry.settings import TelemetrySettings

log = logging.getLogger("wow_telemetry")
TICK_S = 0.5


class TelemetryService:
    def __init__(self, ctx: ServiceContext, settings: TelemetrySettings) -> None:
        self.ctx, self.settings = ctx, settings
        self.monitor = FleetMonitor(
            MonitorConfig(off_pattern_m=settings.off_pattern_m, off_pattern_s=settings.off_pattern_s)
        )
        self.changed = asyncio.Event()
        """Set whenever the fleet view changed, for live streams."""

    def now_gps(self) -> float:
        return float(gps_from_unix(self.ctx.clock.wall_s()))

    # ---- MQTT --------------------------------------------------------------------------------------
    def subscribe(self) -> None:
        mqtt = self.ctx.mqtt
        if mqtt is None:
            return
        tele = topics.all_vessels(TopicKind.TELEMETRY)
        mqtt.route(topics.shared("telemetry", tele), Telemetry, self.on_telemetry, name="telemetry", qos=0)
        mqtt.route(topics.all_vessels(TopicKind.STATUS), VesselStatus, self.on_status, name="status")

    async def on_telemetry(self, topic: str, sample: Telemetry) -> None:
        where = topics.parse_topic(topic)
        if not isinstance(where, topics.VesselTopic) or where.vessel_id != sample.vessel_id:
            raise topics.TopicError(f"{sample.vessel_id} published on {topic}")  # counted as malformed
        self._publish(self.monitor.telemetry(sample, self.now_gps()))
        await self._store(sample)

    async def on_status(self, topic: str, status: VesselStatus) -> None:
        self._publish(self.monitor.status(status))
        self.changed.set()

    async def _store(self, sample: Telemetry) -> None:
        redis = self.ctx.redis
        view = self.monitor.view(sample.vessel_id)
        if redis is None or view is None:
            return
        key = self.settings.redis_key
        pipe = redis.pipeline(transaction=False)
        pipe.hset(key("latest"), sample.vessel_id, view.model_dump_json())
        pipe.lpush(key("history", sample.vessel_id), sample.model_dump_json())
        pipe.ltrim(key("history", sample.vessel_id), 0, self.settings.history - 1)
        await pipe.execute()
        self.changed.set()

    def _publish(self, alerts: list[Alert]) -> None:
        for a in alerts:
            log.info("alert %s", a.message)
            with contextlib.suppress(Exception):  # alerts are best effort on MQTT; the view holds the truth
                self.ctx.publish_event(a)

    async def tick_forever(self) -> None:
        while True:
            await asyncio.sleep(TICK_S)
            alerts = self.monitor.tick(self.now_gps())
            if alerts:
                self._publish(alerts)
                self.changed.set()

    # ---- REST helpers ------------------------------------------------------------------------------
    def fleet(self) -> FleetView:
        return FleetView(
            gps_time_s=self.now_gps(), active_show=self.monitor.active, vessels=self.monitor.views()
        )

    async def history(self, vessel_id: str, limit: int) -> list[Telemetry]:
        redis = self.ctx.require_redis()
        rows = await redis.lrange(self.settings.redis_key("history", vessel_id), 0, limit - 1)
        return [Telemetry.model_validate_json(r) for r in rows]

    async def activate(self, active: ActiveShow) -> None:
        url = f"{self.settings.showstore_url.rstrip('/')}/v1/shows/{active.content_hash}/file"
        try:
            async with httpx.AsyncClient(timeout=30) as client:
                resp = await client.get(url)
        except httpx.HTTPError as exc:
            raise ProblemError(503, "Show store unreachable", f"{url}: {exc}") from exc
        if resp.status_code != 200:
            raise ProblemError(404, "No such show", f"the show store has no show {active.content_hash}")
        show = await asyncio.to_thread(Show.from_bytes, resp.content)
        self.monitor.set_show(show, active)
        self.changed.set()


def lifespan_hook(settings: TelemetrySettings):  # type: ignore[no-untyped-def]
    @contextlib.asynccontextmanager
    async def hook(ctx: ServiceContext) -> AsyncIterator[None]:
        svc = TelemetryService(ctx, settings)
        ctx.extras["telemetry"] = svc
        svc.subscribe()
        ticker = asyncio.create_task(svc.tick_forever())
        try:
            yield
        finally:
            ticker.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await ticker

    return hook
