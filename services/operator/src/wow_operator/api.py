"""The operator's REST surface (/v1): send a signed command, read it back with its acks, read the audit."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, Query, Request
from wow_kit.auth import Authorized
from wow_kit.problems import ProblemError
from wow_proto.operator import Assignment, AssignRequest, AuditLog, CommandRecord, CommandRequest

from wow_operator.assign import assign
from wow_operator.commands import CommandDesk

router = APIRouter(prefix="/v1", tags=["operator"])
NonceId = Annotated[str, Path(pattern=r"^[0-9a-f]{16,64}$")]


def _desk(request: Request) -> CommandDesk:
    desk: CommandDesk = request.app.state.desk
    return desk


@router.post("/commands", status_code=202, response_model=CommandRecord)
async def send(
    req: CommandRequest,
    request: Request,
    who: Authorized,
    wait_s: Annotated[float, Query(ge=0, le=30, description="Wait this long for the first ack [s]")] = 0.0,
) -> CommandRecord:
    """Sign and send; with wait_s, answer once the vessel has acked (or the wait ran out)."""
    desk = _desk(request)
    cmd = await desk.issue(req, who)
    if wait_s > 0:
        record = await desk.wait_ack(cmd.nonce, wait_s)
        if record is not None:
            return record
    return CommandRecord(command=cmd)


@router.get("/commands/{nonce}", response_model=CommandRecord)
async def get_command(nonce: NonceId, request: Request) -> CommandRecord:
    record = await _desk(request).record(nonce)
    if record is None:
        raise ProblemError(404, "No such command", f"no command with nonce {nonce}")
    return record


@router.post("/assign", response_model=Assignment)
async def assign_slots(req: AssignRequest) -> Assignment:
    """Pair physical vessels with show slots (greedy nearest first within the tolerance, or LSAP)."""
    return assign(req)


@router.get("/audit", response_model=AuditLog)
async def audit(request: Request, limit: Annotated[int, Query(ge=1, le=10_000)] = 100) -> AuditLog:
    """Newest first: every command issued and every ack received."""
    return AuditLog(entries=await _desk(request).audit(limit))
