"""The telemetry service's REST surface (/v1): the fleet now, one vessel, its history, a live stream, and
the active show the deviations are measured against."""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator
from typing import Annotated

from fastapi import APIRouter, Depends, Path, Query, Request
from fastapi.responses import StreamingResponse
from wow_kit.auth import Operator, require_reader
from wow_kit.problems import ProblemError
from wow_proto.fleet import ActiveShow, AlertLog, FleetView, RunReport, VesselView
from wow_proto.telemetry import Telemetry

from wow_telemetry.service import TelemetryService

router = APIRouter(prefix="/v1", tags=["telemetry"], dependencies=[Depends(require_reader)])
VesselIdPath = Annotated[str, Path(pattern=r"^[a-z0-9][a-z0-9-]{0,31}$")]
STREAM_MAX_HZ = 5.0


def _svc(request: Request) -> TelemetryService:
    svc: TelemetryService = request.app.state.telemetry
    return svc


@router.get("/fleet", response_model=FleetView)
async def fleet(request: Request) -> FleetView:
    return await _svc(request).fleet()


@router.get("/alerts", response_model=AlertLog)
async def alerts(request: Request, limit: Annotated[int, Query(ge=1, le=10_000)] = 500) -> AlertLog:
    """Every alert raised or cleared, newest first (a capped log)."""
    return AlertLog(alerts=await _svc(request).alerts(limit))


@router.get("/report", response_model=RunReport)
async def report(request: Request) -> RunReport:
    """How each vessel did against the active show, and every flag raised since (newest first).

    Ground truth is not the shore's to know: ``min_separation_m`` stays empty here (``wow report`` fills it
    in from a simulated fleet's truth logs)."""
    svc = _svc(request)
    view = await svc.fleet()
    scores = {v.vessel_id: v.score for v in view.vessels if v.score is not None}
    raised = [r for r in await svc.alerts(10_000) if r.alert.active]
    return RunReport(
        content_hash=view.active_show.content_hash if view.active_show else None,
        vessels=scores,
        max_deviation_m=max((s.max_pos_m for s in scores.values()), default=0.0),
        flags_raised=raised,
    )


@router.get("/fleet/stream")
async def stream(request: Request) -> StreamingResponse:
    """Server-sent events: the fleet view whenever it changes, at most 5 times a second."""
    svc = _svc(request)

    async def events() -> AsyncIterator[bytes]:
        yield b": connected\n\n"
        while not await request.is_disconnected():
            try:
                await asyncio.wait_for(svc.changed.wait(), timeout=5.0)
            except TimeoutError:
                yield b": keep-alive\n\n"
                continue
            svc.changed.clear()
            yield b"event: fleet\ndata: " + (await svc.fleet()).to_json_bytes() + b"\n\n"
            await asyncio.sleep(1.0 / STREAM_MAX_HZ)

    return StreamingResponse(events(), media_type="text/event-stream", headers={"Cache-Control": "no-cache"})


@router.get("/fleet/{vessel_id}", response_model=VesselView)
async def vessel(vessel_id: VesselIdPath, request: Request) -> VesselView:
    view = await _svc(request).vessel(vessel_id)
    if view is None:
        raise ProblemError(404, "Unknown vessel", f"nothing heard from {vessel_id}")
    return view


@router.get("/fleet/{vessel_id}/history", response_model=list[Telemetry])
async def history(
    vessel_id: VesselIdPath, request: Request, limit: Annotated[int, Query(ge=1, le=100_000)] = 100
) -> list[Telemetry]:
    """The newest samples first, from the ring buffer in Redis."""
    return await _svc(request).history(vessel_id, limit)


@router.put("/active-show", response_model=FleetView)
async def set_active_show(active: ActiveShow, request: Request, _who: Operator) -> FleetView:
    svc = _svc(request)
    await svc.activate(active)
    return await svc.fleet()


@router.delete("/active-show", status_code=204)
async def clear_active_show(request: Request, _who: Operator) -> None:
    await _svc(request).activate(None)
