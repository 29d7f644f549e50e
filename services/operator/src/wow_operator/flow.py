"""The show flow an operator walks: SITL validation → upload → to the start → preflight → start → watch.

Upload (pairing the vessels online with slots by least squared distance unless told otherwise) sends each
assigned vessel a signed load_show with the show store URL and its slot, and waits for the vessels to
fetch, verify and ack the hash. To the start sends them all, together, to their first poses. Preflight
reads the show store and the telemetry service and judges (``preflight.evaluate``). Start re-runs
preflight, arms every vessel on the hash, tells telemetry the start time, and sends start_at on a shared
GPS time after a countdown. If any vessel does not take the start
the whole assigned fleet is aborted: a boat parked at its first pose while the others fly is in their way.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
from collections.abc import AsyncIterator

import httpx
from wow_kit.context import ServiceContext
from wow_kit.heavy import run_apart
from wow_kit.problems import ProblemError
from wow_proto.commands import (
    AbortArgs,
    AckResult,
    ArmArgs,
    CommandArgs,
    GoToStartArgs,
    LoadShowArgs,
    StartAtArgs,
)
from wow_proto.fleet import ActiveShow
from wow_proto.operator import (
    FRAME_DIAGONAL_M,
    AssignRequest,
    CommandRecord,
    CommandRequest,
    Position,
    PreflightReport,
    PreflightRequest,
    StartReport,
    StartRequest,
    ToStartReport,
    ToStartRequest,
    UploadReport,
    UploadRequest,
    VesselUpload,
)
from wow_proto.show_sampler import Show
from wow_proto.timebase import gps_from_unix

from wow_operator.assign import assign
from wow_operator.commands import CommandDesk
from wow_operator.live import LiveBook
from wow_operator.preflight import evaluate
from wow_operator.settings import OperatorSettings
from wow_operator.shore import Shore, online_vessels

ACK_WAIT_S = 10.0
"""How long arm and start wait for the fleet's acks [s]."""
MIN_JERK_PEAK = 1.875
"""Peak over mean speed of a min-jerk profile [1]."""
MIN_TRANSIT_S = 5.0
"""[s]"""


class ShowFlow:
    def __init__(
        self, ctx: ServiceContext, settings: OperatorSettings, desk: CommandDesk, shore: Shore
    ) -> None:
        self.ctx, self.settings, self.desk, self.shore = ctx, settings, desk, shore
        self._first_poses: dict[str, dict[str, tuple[float, float]]] = {}

    def now_gps(self) -> float:
        return float(gps_from_unix(self.ctx.clock.wall_s()))

    async def first_poses(self, content_hash: str) -> dict[str, tuple[float, float]]:
        """Slot → first position (x_m, y_m) [m; local ENU], cached per show (shows are immutable)."""
        if content_hash not in self._first_poses:
            show = await asyncio.to_thread(Show.from_bytes, await self.shore.show_file(content_hash))
            poses = {}
            for vid in show.vessel_ids:
                m = show.motion_at(vid, [0.0])
                poses[vid] = (float(m["x_m"][0]), float(m["y_m"][0]))
            self._first_poses = {content_hash: poses}  # one show at a time is what an operator flies
        return self._first_poses[content_hash]

    # ---- upload ------------------------------------------------------------------------------------
    async def upload(self, req: UploadRequest, who: str) -> UploadReport:
        stored = await self.shore.stored_show(req.content_hash)
        slots = await self.first_poses(req.content_hash)
        pairs = await self._pairs(req, slots)
        unknown = sorted({slot for _, slot in pairs} - set(slots))
        if unknown:
            raise ProblemError(422, "Unknown slots", f"the show has no slots {', '.join(unknown[:20])}")
        url = self.shore.show_url_for_vessels(req.content_hash, self.ctx.clock.wall_s())
        records = await self._fan_out(
            [
                (
                    vid,
                    LoadShowArgs(
                        show_id=stored.show_id, content_hash=req.content_hash, url=url, slot_id=slot
                    ),
                )
                for vid, slot in pairs
            ],
            who,
            req.wait_s,
            accepted_is_final=False,
        )
        vessels = [
            _upload_line(vid, slot, rec, req.content_hash)
            for (vid, slot), rec in zip(pairs, records, strict=True)
        ]
        report = UploadReport(content_hash=req.content_hash, ok=all(v.ok for v in vessels), vessels=vessels)
        await self.ctx.require_redis().set(
            self.settings.redis_key("upload", req.content_hash), report.to_json_bytes()
        )
        return report

    async def _pairs(
        self, req: UploadRequest, slots: dict[str, tuple[float, float]]
    ) -> list[tuple[str, str]]:
        if req.pairs:
            return [(p.vessel_id, p.slot_id) for p in req.pairs]
        if req.method == "identity":
            return [(s, s) for s in slots]
        fleet = await self.shore.fleet()
        here = [
            Position(id=v.vessel_id, x_m=v.telemetry.state.x_m, y_m=v.telemetry.state.y_m)
            for v in fleet.vessels
            if v.telemetry is not None and (v.status is None or v.status.availability == "online")
        ]
        if len(here) < len(slots):
            raise ProblemError(409, "Too few vessels", f"{len(here)} vessels online for {len(slots)} slots")
        wanted = [Position(id=s, x_m=x, y_m=y) for s, (x, y) in slots.items()]
        request = AssignRequest(vessels=here, slots=wanted, method="capt", tolerance_m=FRAME_DIAGONAL_M)
        result = await run_apart(assign, request)  # off the loop and its GIL, behind everything else
        return [(p.vessel_id, p.slot_id) for p in result.pairs]

    # ---- to the start ------------------------------------------------------------------------------
    async def to_start(self, req: ToStartRequest, who: str) -> ToStartReport:
        """Every vessel straight to its first pose, leaving and arriving together (min-jerk in time)."""
        upload = await self.last_upload(req.content_hash)
        poses, fleet = await asyncio.gather(self.first_poses(req.content_hash), self.shore.fleet())
        where = {v.vessel_id: v.telemetry.state for v in fleet.vessels if v.telemetry is not None}
        missing = [u.vessel_id for u in upload.vessels if u.vessel_id not in where]
        if missing:
            raise ProblemError(409, "Vessels unheard", f"no telemetry from {', '.join(missing[:20])}")
        longest = max(
            math.hypot(
                where[u.vessel_id].x_m - poses[u.slot_id][0], where[u.vessel_id].y_m - poses[u.slot_id][1]
            )
            for u in upload.vessels
        )
        depart = self.now_gps() + req.lead_s
        arrive = depart + max(MIN_TRANSIT_S, MIN_JERK_PEAK * longest / req.max_speed_mps)
        vessels = [u.vessel_id for u in upload.vessels]
        args = GoToStartArgs(depart_gps_s=depart, arrive_gps_s=arrive)
        accepted = await self._all_ok(vessels, args, who, final=True)
        return ToStartReport(
            content_hash=req.content_hash,
            depart_gps_time_s=depart,
            arrive_gps_time_s=arrive,
            longest_m=longest,
            accepted=accepted,
            refused=[v for v in vessels if v not in accepted],
        )

    async def last_upload(self, content_hash: str) -> UploadReport:
        raw = await self.ctx.require_redis().get(self.settings.redis_key("upload", content_hash))
        if raw is None:
            raise ProblemError(
                409, "Not uploaded", f"show {content_hash[:12]} has not been uploaded to the fleet"
            )
        return UploadReport.model_validate_json(raw)

    # ---- preflight ---------------------------------------------------------------------------------
    async def preflight(self, req: PreflightRequest) -> PreflightReport:
        upload = await self.last_upload(req.content_hash)
        stored, poses, fleet = await asyncio.gather(
            self.shore.stored_show(req.content_hash), self.first_poses(req.content_hash), self.shore.fleet()
        )
        return evaluate(stored, poses, upload.vessels, fleet, req.limits)

    # ---- start -------------------------------------------------------------------------------------
    async def start(self, req: StartRequest, who: str) -> StartReport:
        report = await self.preflight(PreflightRequest(content_hash=req.content_hash, limits=req.limits))
        if not report.ok:
            failed = "; ".join(f"{c.vessel_id or 'show'} {c.name}: {c.detail}" for c in report.failures[:10])
            raise ProblemError(409, "Preflight failed", failed, slug="preflight")
        vessels = [v.vessel_id for v in (await self.last_upload(req.content_hash)).vessels]
        armed = await self._all_ok(vessels, ArmArgs(content_hash=req.content_hash), who, final=False)
        if len(armed) != len(vessels):
            await self._abort(vessels, who)
            raise ProblemError(
                409, "Arming failed", f"only {len(armed)} of {len(vessels)} armed; fleet aborted"
            )
        start = self.now_gps() + req.countdown_s
        await self.shore.set_active_show(ActiveShow(content_hash=req.content_hash, start_gps_time_s=start))
        accepted = await self._all_ok(vessels, StartAtArgs(start_gps_time_s=start), who, final=True)
        if len(accepted) != len(vessels):
            await self._abort(vessels, who)
            raise ProblemError(
                409, "Start failed", f"only {len(accepted)} of {len(vessels)} took the start; fleet aborted"
            )
        return StartReport(
            content_hash=req.content_hash,
            start_gps_time_s=start,
            countdown_s=start - self.now_gps(),
            preflight=report,
            armed=armed,
            accepted=accepted,
        )

    async def fleet_members(self) -> list[str]:
        """Who a fleet command should hear from: every vessel online, and every vessel of the show being
        performed even when it is not (an abort must say which boat of the show did not answer)."""
        fleet = await self.shore.fleet()
        performing: list[str] = []
        if fleet.active_show is not None:
            with contextlib.suppress(ProblemError):
                upload = await self.last_upload(fleet.active_show.content_hash)
                performing = [v.vessel_id for v in upload.vessels]
        return sorted(set(online_vessels(fleet)) | set(performing))

    async def _all_ok(self, vessels: list[str], args: CommandArgs, who: str, *, final: bool) -> list[str]:
        records = await self._fan_out([(v, args) for v in vessels], who, ACK_WAIT_S, accepted_is_final=final)
        good = {AckResult.ACCEPTED, AckResult.COMPLETED} if final else {AckResult.COMPLETED}
        return [v for v, r in zip(vessels, records, strict=True) if r.acks and r.acks[-1].result in good]

    async def _abort(self, vessels: list[str], who: str) -> None:
        await self._fan_out([(v, AbortArgs()) for v in vessels], who, 0.0, accepted_is_final=True)

    async def _fan_out(
        self, orders: list[tuple[str, CommandArgs]], who: str, wait_s: float, *, accepted_is_final: bool
    ) -> list[CommandRecord]:
        """One signed command per vessel, all sent before any wait, then the acks gathered together."""
        cmds = [await self.desk.issue(CommandRequest(vessel_id=v, args=a), who) for v, a in orders]
        return list(
            await asyncio.gather(
                *(self.desk.wait_final(c.nonce, wait_s, accepted_is_final=accepted_is_final) for c in cmds)
            )
        )


def _upload_line(vessel_id: str, slot_id: str, record: CommandRecord, content_hash: str) -> VesselUpload:
    last = record.acks[-1] if record.acks else None
    return VesselUpload(
        vessel_id=vessel_id,
        slot_id=slot_id,
        result=last.result.value if last else None,
        reason=last.reason if last else "no answer",
        show_hash=last.show_hash if last else None,
        ok=last is not None and last.result is AckResult.COMPLETED and last.show_hash == content_hash,
    )


def lifespan_hook(settings: OperatorSettings):  # type: ignore[no-untyped-def]
    @contextlib.asynccontextmanager
    async def hook(ctx: ServiceContext) -> AsyncIterator[None]:
        desk = ctx.extras["desk"]
        assert isinstance(desk, CommandDesk)
        async with httpx.AsyncClient(timeout=30) as client:
            shore = Shore(settings, client)
            ctx.extras["shore"] = shore
            ctx.extras["live"] = LiveBook(ctx, settings)
            flow = ShowFlow(ctx, settings, desk, shore)
            desk.fleet_members = flow.fleet_members
            ctx.extras["flow"] = flow
            yield

    return hook
