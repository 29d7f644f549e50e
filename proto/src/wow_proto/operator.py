"""The operator service's REST contract: signed commands to a vessel or the fleet, their acks, the audit."""

from __future__ import annotations

from datetime import datetime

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
