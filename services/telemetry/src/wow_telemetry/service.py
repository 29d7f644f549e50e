"""The telemetry service: MQTT in, the fleet monitor, Redis out (latest state, views, history), alerts.

Telemetry arrives on a shared subscription (``$share/telemetry/…``), so several workers split the fleet's
messages between them; each message of a vessel may land on any worker. What must agree across workers
lives in Redis:
- the active show (each worker loads it when the key changes);
- each flag's state, swapped atomically (SET … GET) before an alert goes out, so a flag raised on two
  workers at once is announced once;
- the latest sample and a ring buffer (capped list) of samples per vessel, and the fleet view the REST
  surface serves.

Samples are handled in batches (see ``MqttClient.route_batch``) and written to Redis every ``FLUSH_S`` in
one pipeline: the raw payloads as received, so nothing is serialised twice. Alerts do not wait for the
flush. A tick every half second notices vessels that went quiet and picks up a new active show.
"""

from __future__ import annotations

import asyncio
import contextlib
import gc
import logging
from collections import defaultdict
from collections.abc import AsyncIterator
from typing import Any

import httpx
from wow_kit.auth import service_auth
from wow_kit.context import ServiceContext
from wow_kit.mqtt import Parsed
from wow_kit.problems import ProblemError
from wow_proto import topics
from wow_proto.events import Alert
from wow_proto.fleet import ActiveShow, AlertRecord, FleetView, VesselView
from wow_proto.show_sampler import Show
from wow_proto.telemetry import Telemetry, VesselStatus
from wow_proto.timebase import gps_from_unix
from wow_proto.topics import TopicKind

from wow_telemetry.monitor import FleetMonitor, MonitorConfig
from wow_telemetry.settings import TelemetrySettings

log = logging.getLogger("wow_telemetry")
TICK_S = 0.5
FLUSH_S = 0.5
"""How often batched samples go to Redis [s]: at most this much telemetry is lost in a crash."""
TRIM_EVERY = 4
"""Flushes between trims of the history lists: a list runs at most 2 s over its length [1]."""
ALERT_LOG_MAX = 10_000
GC_YOUNG = 50_000
"""Allocations between young-generation collections (default 700) [1]."""
BATCH = 400
"""Samples handled between reads of the socket: small enough that the broker's queue for us never fills
while we work (QoS 0 beyond it is dropped), large enough for the one-pass deviation check [1]."""


class TelemetryService:
    def __init__(self, ctx: ServiceContext, settings: TelemetrySettings) -> None:
        self.ctx, self.settings = ctx, settings
        self.monitor = FleetMonitor(
            MonitorConfig(off_pattern_m=settings.off_pattern_m, off_pattern_s=settings.off_pattern_s)
        )
        self.changed = asyncio.Event()
        """Set whenever the fleet view in Redis changed, for live streams."""
        self._latest: dict[str, bytes] = {}
        self._history: defaultdict[str, list[bytes]] = defaultdict(list)
        self._dirty: set[str] = set()
        self._active_raw: bytes | None = None
        self._flushes = 0
        self.stored = ctx.metrics.counter(
            "wow_telemetry_samples_stored_total",
            "Telemetry samples validated, checked against the show and written to Redis",
        )

    def now_gps(self) -> float:
        return float(gps_from_unix(self.ctx.clock.wall_s()))

    def _k(self, *parts: str) -> str:
        return self.settings.redis_key(*parts)

    # ---- MQTT --------------------------------------------------------------------------------------
    def subscribe(self) -> None:
        mqtt = self.ctx.mqtt
        if mqtt is None:
            return
        tele = topics.shared("telemetry", topics.all_vessels(TopicKind.TELEMETRY))
        mqtt.route_batch(tele, Telemetry, self.on_batch, name="telemetry", qos=0, max_batch=BATCH)
        mqtt.route(topics.all_vessels(TopicKind.STATUS), VesselStatus, self.on_status, name="status")

    async def on_batch(self, batch: list[Parsed[Telemetry]]) -> None:
        samples = []
        for item in batch:
            where = topics.parse_topic(item.topic)
            if not isinstance(where, topics.VesselTopic) or where.vessel_id != item.message.vessel_id:
                assert self.ctx.mqtt is not None
                self.ctx.mqtt.count_malformed("telemetry", item.topic, f"{item.message.vessel_id} on it")
                continue
            samples.append(item.message)
            vid = item.message.vessel_id
            self._latest[vid] = item.payload
            self._history[vid].append(item.payload)
            self._dirty.add(vid)
        if samples:
            await self._publish(self.monitor.telemetry_batch(samples, self.now_gps()))

    async def on_status(self, topic: str, status: VesselStatus) -> None:
        await self._publish(self.monitor.status(status))
        self._dirty.add(status.vessel_id)

    async def _publish(self, alerts: list[Alert]) -> None:
        for a in alerts:
            if not await self._flag_changed(a):
                continue  # another worker announced it already
            log.info("alert %s", a.message)
            with contextlib.suppress(Exception):  # alerts are best effort on MQTT; the view holds the truth
                self.ctx.publish_event(a)
            await self._log_alert(a)

    async def _flag_changed(self, a: Alert) -> bool:
        redis = self.ctx.redis
        if redis is None:
            return True
        old = await redis.set(
            self._k("flag", a.vessel_id, a.flag.value), b"1" if a.active else b"0", get=True
        )
        return (old == b"1") != a.active

    async def _log_alert(self, a: Alert) -> None:
        if self.ctx.redis is None:
            return
        record = AlertRecord(at_gps_s=self.now_gps(), alert=a)
        await self.ctx.redis.xadd(
            self._k("alerts"), {"r": record.to_json_bytes()}, maxlen=ALERT_LOG_MAX, approximate=True
        )

    # ---- Redis -------------------------------------------------------------------------------------
    async def flush(self) -> None:
        """Write what came in since the last flush: latest samples, history, views of changed vessels.

        A view is stored without its sample (the raw sample sits beside it in ``latest``), so nothing is
        serialised twice; history lists are trimmed every ``TRIM_EVERY`` flushes, not every time."""
        redis = self.ctx.redis
        if redis is None or not self._dirty:
            return
        latest, history, dirty = self._latest, self._history, self._dirty
        self._latest, self._history, self._dirty = {}, defaultdict(list), set()
        views = {
            vid: v.to_json_bytes()
            for vid in dirty
            if (v := self.monitor.view(vid, with_telemetry=False)) is not None
        }
        self._flushes += 1
        trim = self._flushes % TRIM_EVERY == 0
        pipe = redis.pipeline(transaction=False)
        if latest:
            pipe.hset(self._k("latest"), mapping=latest)  # type: ignore[arg-type]
        if views:
            pipe.hset(self._k("views"), mapping=views)  # type: ignore[arg-type]
        for vid, rows in history.items():
            key = self._k("history", vid)
            pipe.lpush(key, *rows)
            if trim:
                pipe.ltrim(key, 0, self.settings.history - 1)
        await pipe.execute()
        self.stored.inc(sum(len(rows) for rows in history.values()))
        self.changed.set()

    async def flush_forever(self) -> None:
        while True:
            await asyncio.sleep(FLUSH_S)
            try:
                await self.flush()
            except Exception:  # Redis away for a moment: keep ingesting, the next flush carries on
                log.exception("telemetry flush failed")

    async def tick_forever(self) -> None:
        while True:
            await asyncio.sleep(TICK_S)
            try:
                await self._follow_active_show()
                alerts = self.monitor.tick(self.now_gps())
                self._dirty |= {a.vessel_id for a in alerts}
                await self._publish(alerts)
            except Exception:
                log.exception("telemetry tick failed")

    # ---- the active show, shared through Redis -----------------------------------------------------
    async def _follow_active_show(self) -> None:
        redis = self.ctx.redis
        if redis is None:
            return
        got = await redis.get(self._k("active"))
        raw = got.encode() if isinstance(got, str) else got
        if raw == self._active_raw:
            return
        active = ActiveShow.model_validate_json(raw) if raw else None
        show = await self._fetch_show(active.content_hash) if active else None
        self.monitor.set_show(show, active)
        self._active_raw = raw
        gc.freeze()  # the show is long-lived: keep the collector from walking it
        self._dirty |= set(self.monitor.vessels)

    async def activate(self, active: ActiveShow | None) -> None:
        """Make a show active (or none) for every worker; the show must be in the show store."""
        if active is not None:
            self.monitor.set_show(await self._fetch_show(active.content_hash), active)
            gc.freeze()
        else:
            self.monitor.set_show(None, None)
        redis = self.ctx.require_redis()
        if active is None:
            await redis.delete(self._k("active"))
            self._active_raw = None
        else:
            self._active_raw = active.to_json_bytes()
            await redis.set(self._k("active"), self._active_raw)
        self._dirty |= set(self.monitor.vessels)
        await self.flush()

    async def _fetch_show(self, content_hash: str) -> Show:
        url = f"{self.settings.showstore_url.rstrip('/')}/v1/shows/{content_hash}/file"
        try:
            async with httpx.AsyncClient(timeout=30) as client:
                resp = await client.get(url, headers=service_auth(self.settings))
        except httpx.HTTPError as exc:
            raise ProblemError(503, "Show store unreachable", f"{url}: {exc}") from exc
        if resp.status_code == 404:
            raise ProblemError(404, "No such show", f"the show store has no show {content_hash}")
        if resp.status_code != 200:
            raise ProblemError(
                502, "Show store failed", f"{url} answered {resp.status_code}: {resp.text[:200]}"
            )
        return await asyncio.to_thread(Show.from_bytes, resp.content)

    # ---- REST helpers ------------------------------------------------------------------------------
    async def fleet(self) -> FleetView:
        redis = self.ctx.require_redis()
        views, latest = await asyncio.gather(
            redis.hgetall(self._k("views")), redis.hgetall(self._k("latest"))
        )
        out = [_joined(raw, latest.get(vid)) for vid, raw in views.items()]
        return FleetView(
            gps_time_s=self.now_gps(),
            active_show=self.monitor.active,
            vessels=sorted(out, key=lambda v: v.vessel_id),
        )

    async def vessel(self, vessel_id: str) -> VesselView | None:
        redis = self.ctx.require_redis()
        raw, sample = await asyncio.gather(
            redis.hget(self._k("views"), vessel_id), redis.hget(self._k("latest"), vessel_id)
        )
        return _joined(raw, sample) if raw else None

    async def history(self, vessel_id: str, limit: int) -> list[Telemetry]:
        rows = await self.ctx.require_redis().lrange(self._k("history", vessel_id), 0, limit - 1)
        return [Telemetry.model_validate_json(r) for r in rows]

    async def alerts(self, limit: int) -> list[AlertRecord]:
        rows: Any = await self.ctx.require_redis().xrevrange(self._k("alerts"), count=limit)
        return [AlertRecord.model_validate_json(fields[b"r"]) for _, fields in rows]


def _tune_gc() -> None:
    """Thousands of samples a second allocate millions of short-lived objects; with the default thresholds
    the collector rescans the whole heap (the app, the show) so often that validation appeared to cost six
    times what it does (measured with py-spy under bench/ingest.py). Our objects form no cycles to speak of,
    so collect young objects rarely and leave what startup built out of it (gc.freeze)."""
    gc.collect()
    gc.freeze()
    gc.set_threshold(GC_YOUNG, 50, 100)


def _joined(view: bytes | str, sample: bytes | str | None) -> VesselView:
    v = VesselView.model_validate_json(view)
    return v.model_copy(update={"telemetry": Telemetry.model_validate_json(sample)}) if sample else v


def lifespan_hook(settings: TelemetrySettings):  # type: ignore[no-untyped-def]
    @contextlib.asynccontextmanager
    async def hook(ctx: ServiceContext) -> AsyncIterator[None]:
        svc = TelemetryService(ctx, settings)
        ctx.extras["telemetry"] = svc
        svc.subscribe()
        _tune_gc()
        tasks = [asyncio.create_task(svc.tick_forever()), asyncio.create_task(svc.flush_forever())]
        try:
            yield
        finally:
            for t in tasks:
                t.cancel()
            await asyncio.gather(*tasks, return_exceptions=True)
            with contextlib.suppress(Exception):
                await svc.flush()

    return hook
