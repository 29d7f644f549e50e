"""The operator service's REST contract: signed commands to a vessel or the fleet, their acks, the audit."""

from __future__ import annotations

from datetime import datetime
from typing import Literal

from pydantic import Field

from wow_proto.base import WowModel
from wow_proto.commands import Ack, Command, CommandArgs
from wow_proto.ids import Nonce, VesselId


class CommandRequest(WowModel):
    """What the operator asks; the service signs it, numbers it and stamps it with GPS time."""

    vessel_id: VesselId | None = Field(default=None, description="One vessel; None sends to the whole fleet")
    args: CommandArgs
    lifetime_s: float = Field(default=10.0, gt=0, le=300, description="How long the command stays valid [s]")


class CommandRecord(WowModel):
    command: Command
    acks: list[Ack] = Field(default_factory=list)


class AuditEntry(WowModel):
    """Who did what, when, and what came of it: one per command issued and one per ack received."""

    at: datetime
    who: str = Field(max_length=64)
    event: str = Field(max_length=16, description="issued or ack")
    kind: str = Field(max_length=32)
    target: str = Field(max_length=64, description="A vessel id, or fleet")
    seq: int = Field(ge=0, description="Command seq [1]")
    nonce: Nonce
    result: str | None = Field(default=None, max_length=16)
    reason: str | None = Field(default=None, max_length=500)


class AuditLog(WowModel):
    entries: list[AuditEntry]


class Position(WowModel):
    id: str = Field(
        min_length=1, max_length=64, description="A vessel id, or a show slot (its show vessel id)"
    )
    x_m: float = Field(description="East [m; local ENU]")
    y_m: float = Field(description="North [m; local ENU]")


class AssignRequest(WowModel):
    """Which physical vessel flies which show slot: vessels where they are, slots at the show's first pose."""

    vessels: list[Position] = Field(min_length=1, max_length=5000)
    slots: list[Position] = Field(min_length=1, max_length=5000)
    method: Literal["greedy", "lsap"] = "greedy"
    tolerance_m: float = Field(default=5.0, gt=0, description="Farthest a vessel may be from its slot [m]")


class Pairing(WowModel):
    vessel_id: str = Field(max_length=64)
    slot_id: str = Field(max_length=64)
    distance_m: float = Field(ge=0, description="Vessel to slot [m]")


class Assignment(WowModel):
    pairs: list[Pairing]
    unassigned_vessels: list[str]
    unfilled_slots: list[str]
    total_m: float = Field(ge=0, description="Sum of the pairs' distances [m]")
