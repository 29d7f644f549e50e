"""The operator's REST surface (/v1): send a signed command, read it back with its acks, read the audit."""

from __future__ import annotations

import contextlib
from collections.abc import Awaitable
from typing import Annotated, TypeVar

from fastapi import APIRouter, Depends, Path, Query, Request, Response
from pydantic import BaseModel
from wow_kit.apart import answer_apart, json_body
from wow_kit.auth import Operator, Reader, require_reader
from wow_kit.problems import ProblemError
from wow_proto.operator import (
    Assignment,
    AssignRequest,
    AuditLog,
    CommandReport,
    CommandRequest,
    FlowStepName,
    LiveState,
    PreflightReport,
    PreflightRequest,
    SimJob,
    SimJobRequest,
    StartReport,
    StartRequest,
    ToStartReport,
    ToStartRequest,
    UploadReport,
    UploadRequest,
)

from wow_operator.assign import assign
from wow_operator.commands import CommandDesk
from wow_operator.flow import ShowFlow
from wow_operator.live import LiveBook, modes_of, next_steps, summarise
from wow_operator.simjobs import SimJobs

router = APIRouter(prefix="/v1", tags=["operator"], dependencies=[Depends(require_reader)])
NonceId = Annotated[str, Path(pattern=r"^[0-9a-f]{16,64}$")]
JobId = Annotated[str, Path(pattern=r"^[0-9a-f]{16}$")]
M = TypeVar("M", bound=BaseModel)


def _desk(request: Request) -> CommandDesk:
    desk: CommandDesk = request.app.state.desk
    return desk


def _flow(request: Request) -> ShowFlow:
    flow: ShowFlow = request.app.state.flow
    return flow


def _book(request: Request) -> LiveBook:
    book: LiveBook = request.app.state.live
    return book


async def _logged(
    request: Request, step: FlowStepName, who: str, content_hash: str | None, run: Awaitable[M]
) -> M:
    """Run one flow step and write its outcome (or its refusal, with the reason) to the Live log."""
    book, now = _book(request), _flow(request).now_gps()
    try:
        answer = await run
    except ProblemError as exc:
        await book.note(step, False, f"{exc.title}: {exc.detail or ''}", who, now, content_hash)
        raise
    ok, line = summarise(answer)
    await book.note(step, ok, line, who, now, content_hash)
    if isinstance(answer, UploadReport | ToStartReport | StartReport):
        await book.remember(answer)
    return answer


def _jobs(request: Request) -> SimJobs:
    jobs: SimJobs = request.app.state.simjobs
    return jobs


@router.post("/commands", status_code=202, response_model=CommandReport)
async def send(
    req: CommandRequest,
    request: Request,
    who: Operator,
    wait_s: Annotated[
        float, Query(ge=0, le=30, description="Wait this long for every targeted vessel to answer [s]")
    ] = 0.0,
) -> CommandReport:
    """Sign and send. With wait_s, answer once every targeted vessel has acked (or the wait ran out); the
    answer says, per vessel, acked / rejected (why) / failed / no answer. 503 when the broker does not take
    the command."""
    desk = _desk(request)

    async def run() -> CommandReport:
        cmd = await desk.issue(req, who)
        record = await desk.wait_ack(cmd.nonce, wait_s) if wait_s > 0 else await desk.record(cmd.nonce)
        if record is None:
            raise ProblemError(503, "Command record lost", "the command went out but its record is gone")
        return CommandReport.of(record)

    return await _logged(request, "command", who, None, run())


@router.get("/commands/{nonce}", response_model=CommandReport)
async def get_command(nonce: NonceId, request: Request) -> CommandReport:
    record = await _desk(request).record(nonce)
    if record is None:
        raise ProblemError(404, "No such command", f"no command with nonce {nonce}")
    return CommandReport.of(record)


@router.post("/assign", response_model=Assignment, **json_body(AssignRequest))
async def assign_slots(request: Request) -> Response:
    """Pair physical vessels with show slots (greedy nearest first within the tolerance, LSAP, or CAPT).
    The body is read, checked and answered in a worker process: the event loop, and with it /healthz and
    every command, never waits on a fleet-sized request."""
    return await answer_apart(request, AssignRequest, assign)


@router.get("/audit", response_model=AuditLog)
async def audit(request: Request, limit: Annotated[int, Query(ge=1, le=10_000)] = 100) -> AuditLog:
    """Newest first: every command issued and every ack received."""
    return AuditLog(entries=await _desk(request).audit(limit))


@router.post("/upload", response_model=UploadReport)
async def upload(req: UploadRequest, request: Request, who: Operator) -> UploadReport:
    """Load a stored show onto the assigned vessels; they fetch it from the show store and ack its hash."""
    return await _logged(request, "upload", who, req.content_hash, _flow(request).upload(req, who))


@router.post("/sim-jobs", status_code=202, response_model=SimJob)
async def submit_sim(req: SimJobRequest, request: Request, _who: Operator) -> SimJob:
    """Fly the show for the whole fleet in SITL; the verdict is stored with the show (preflight needs it)."""
    return await _jobs(request).submit(req)


@router.get("/sim-jobs/{job_id}", response_model=SimJob)
async def get_sim(
    job_id: JobId,
    request: Request,
    wait_s: Annotated[float, Query(ge=0, le=600, description="Wait this long for the job to end [s]")] = 0.0,
) -> SimJob:
    return await _jobs(request).get(job_id, wait_s)


@router.post("/to-start", response_model=ToStartReport)
async def to_start(req: ToStartRequest, request: Request, who: Operator) -> ToStartReport:
    """Send the uploaded vessels to their first poses, all leaving and arriving together."""
    return await _logged(request, "to-start", who, req.content_hash, _flow(request).to_start(req, who))


@router.post("/preflight", response_model=PreflightReport)
async def preflight(req: PreflightRequest, request: Request, who: Reader) -> PreflightReport:
    """Is the fleet ready for this show: SITL passed, same hash, clocks, positions, batteries, faults."""
    return await _logged(request, "preflight", who, req.content_hash, _flow(request).preflight(req))


@router.post("/start", response_model=StartReport)
async def start(req: StartRequest, request: Request, who: Operator) -> StartReport:
    """Preflight (409 if it fails), arm, then start every vessel at one GPS time after the countdown."""
    return await _logged(request, "start", who, req.content_hash, _flow(request).start(req, who))


@router.get("/live", response_model=LiveState)
async def live(request: Request) -> LiveState:
    """The show flow as it stands: the show last uploaded, its SITL verdict, transit and start, each vessel's
    mode, what can be done now, and the log of every step (newest first). What a Studio reads on load."""
    state, log = await _book(request).read()
    flow = _flow(request)
    modes: dict[str, str] = {}
    with contextlib.suppress(ProblemError):  # telemetry down: the flow's own record still stands
        modes = modes_of(await flow.shore.fleet())
    sim = None
    if state.content_hash is not None:
        with contextlib.suppress(ProblemError):  # a show the store has lost: the state still says which
            sim = (await flow.shore.stored_show(state.content_hash)).sim
    return state.model_copy(
        update={
            "sim": sim,
            "modes": modes,
            "next_steps": next_steps(state.content_hash, sim, modes),
            "log": log,
        }
    )
