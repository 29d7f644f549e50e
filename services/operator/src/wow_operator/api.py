"""The operator's REST surface (/v1): send a signed command, read it back with its acks, read the audit."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, Path, Query, Request
from wow_kit.auth import Operator, require_reader
from wow_kit.heavy import run_heavy
from wow_kit.problems import ProblemError
from wow_proto.operator import (
    Assignment,
    AssignRequest,
    AuditLog,
    CommandReport,
    CommandRequest,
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
from wow_operator.simjobs import SimJobs

router = APIRouter(prefix="/v1", tags=["operator"], dependencies=[Depends(require_reader)])
NonceId = Annotated[str, Path(pattern=r"^[0-9a-f]{16,64}$")]
JobId = Annotated[str, Path(pattern=r"^[0-9a-f]{16}$")]


def _desk(request: Request) -> CommandDesk:
    desk: CommandDesk = request.app.state.desk
    return desk


def _flow(request: Request) -> ShowFlow:
    flow: ShowFlow = request.app.state.flow
    return flow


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
    cmd = await desk.issue(req, who)
    record = await desk.wait_ack(cmd.nonce, wait_s) if wait_s > 0 else await desk.record(cmd.nonce)
    if record is None:
        raise ProblemError(503, "Command record lost", "the command went out but its record is gone")
    return CommandReport.of(record)


@router.get("/commands/{nonce}", response_model=CommandReport)
async def get_command(nonce: NonceId, request: Request) -> CommandReport:
    record = await _desk(request).record(nonce)
    if record is None:
        raise ProblemError(404, "No such command", f"no command with nonce {nonce}")
    return CommandReport.of(record)


@router.post("/assign", response_model=Assignment)
async def assign_slots(req: AssignRequest) -> Assignment:
    """Pair physical vessels with show slots (greedy nearest first within the tolerance, or LSAP). The
    work runs on a thread: the event loop, and with it /healthz and every command, never waits on it."""
    return await run_heavy(assign, req)


@router.get("/audit", response_model=AuditLog)
async def audit(request: Request, limit: Annotated[int, Query(ge=1, le=10_000)] = 100) -> AuditLog:
    """Newest first: every command issued and every ack received."""
    return AuditLog(entries=await _desk(request).audit(limit))


@router.post("/upload", response_model=UploadReport)
async def upload(req: UploadRequest, request: Request, who: Operator) -> UploadReport:
    """Load a stored show onto the assigned vessels; they fetch it from the show store and ack its hash."""
    return await _flow(request).upload(req, who)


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
    return await _flow(request).to_start(req, who)


@router.post("/preflight", response_model=PreflightReport)
async def preflight(req: PreflightRequest, request: Request) -> PreflightReport:
    """Is the fleet ready for this show: SITL passed, same hash, clocks, positions, batteries, faults."""
    return await _flow(request).preflight(req)


@router.post("/start", response_model=StartReport)
async def start(req: StartRequest, request: Request, who: Operator) -> StartReport:
    """Preflight (409 if it fails), arm, then start every vessel at one GPS time after the countdown."""
    return await _flow(request).start(req, who)
