"""Commands to vessels and their acks.

A command is signed with HMAC-SHA256 over its canonical JSON (the signature field left empty). Receivers
reject a command whose seq does not grow, whose expires_at has passed, or whose signature does not verify.
"""

from __future__ import annotations

import hashlib
import hmac
from enum import StrEnum
from typing import Annotated, Literal

from pydantic import Field, model_validator

from wow_proto.base import WowModel
from wow_proto.ids import Nonce, ObjectId, Sha256Hex, VesselId
from wow_proto.timebase import GpsTime


class CommandKind(StrEnum):
    LOAD_SHOW = "load_show"
    GO_TO_START = "go_to_start"
    ARM = "arm"
    START_AT = "start_at"
    ABORT = "abort"
    HOLD = "hold"
    RESUME = "resume"
    RETURN_TO_SHORE = "return_to_shore"
    LIGHTS_OFF = "lights_off"
    LIGHTS_ON = "lights_on"
    SET_PARAM = "set_param"


class LoadShowArgs(WowModel):
    kind: Literal["load_show"] = "load_show"
    show_id: ObjectId
    content_hash: Sha256Hex
    url: str = Field(min_length=1, max_length=2048, description="Where the vessel fetches its show part")
    slot_id: VesselId | None = Field(
        default=None, description="The show slot (track) this vessel flies; None = its own vessel id"
    )


class GoToStartArgs(WowModel):
    """Leave at depart, be at the show's first pose at arrive, on a straight min-jerk path.

    Every vessel gets the same two times, so the whole fleet moves in step: with slots assigned by least
    squared distance, straight synchronised paths keep hulls apart (Turpin et al., CAPT)."""

    kind: Literal["go_to_start"] = "go_to_start"
    depart_gps_s: GpsTime
    arrive_gps_s: GpsTime

    @model_validator(mode="after")
    def _ordered(self) -> GoToStartArgs:
        if self.arrive_gps_s <= self.depart_gps_s:
            raise ValueError("arrive_gps_s must be after depart_gps_s")
        return self


class ArmArgs(WowModel):
    kind: Literal["arm"] = "arm"
    content_hash: Sha256Hex


class StartAtArgs(WowModel):
    kind: Literal["start_at"] = "start_at"
    start_gps_time_s: GpsTime


class AbortArgs(WowModel):
    kind: Literal["abort"] = "abort"


class HoldArgs(WowModel):
    kind: Literal["hold"] = "hold"


class ResumeArgs(WowModel):
    kind: Literal["resume"] = "resume"


class ReturnToShoreArgs(WowModel):
    kind: Literal["return_to_shore"] = "return_to_shore"
    speed_mps: float = Field(default=0.4, gt=0, le=0.8, description="Transit speed home [m/s]")


class LightsOffArgs(WowModel):
    kind: Literal["lights_off"] = "lights_off"


class LightsOnArgs(WowModel):
    kind: Literal["lights_on"] = "lights_on"


class SetParamArgs(WowModel):
    kind: Literal["set_param"] = "set_param"
    name: str = Field(pattern=r"^[a-z][a-z0-9_.]{0,63}$")
    value: float | bool | str = Field(description="New value, in the unit the parameter name carries [–]")


CommandArgs = Annotated[
    LoadShowArgs
    | GoToStartArgs
    | ArmArgs
    | StartAtArgs
    | AbortArgs
    | HoldArgs
    | ResumeArgs
    | ReturnToShoreArgs
    | LightsOffArgs
    | LightsOnArgs
    | SetParamArgs,
    Field(discriminator="kind"),
]


class CommandTarget(WowModel):
    scope: Literal["vessel", "fleet"]
    vessel_id: VesselId | None = None

    @model_validator(mode="after")
    def _id_matches_scope(self) -> CommandTarget:
        if (self.scope == "vessel") != (self.vessel_id is not None):
            raise ValueError("vessel scope needs a vessel_id; fleet scope must not have one")
        return self

    @classmethod
    def vessel(cls, vessel_id: str) -> CommandTarget:
        return cls(scope="vessel", vessel_id=vessel_id)

    @classmethod
    def fleet(cls) -> CommandTarget:
        return cls(scope="fleet")


class Command(WowModel):
    target: CommandTarget
    kind: CommandKind
    seq: int = Field(ge=0, description="Issuer sequence number; must grow per receiver [1]")
    issued_at_gps_s: GpsTime
    expires_at_gps_s: GpsTime
    nonce: Nonce
    issuer: str = Field(min_length=1, max_length=64, description="Who issued it (operator user)")
    args: CommandArgs
    signature: str | None = Field(default=None, pattern=r"^[0-9a-f]{64}$", description="HMAC-SHA256, hex")

    @model_validator(mode="after")
    def _consistent(self) -> Command:
        if self.args.kind != self.kind.value:
            raise ValueError(f"args.kind {self.args.kind!r} does not match kind {self.kind.value!r}")
        if self.expires_at_gps_s <= self.issued_at_gps_s:
            raise ValueError("expires_at_gps_s must be after issued_at_gps_s")
        return self

    def signing_bytes(self) -> bytes:
        return self.model_copy(update={"signature": None}).to_json_bytes()


SEQ_PER_S = 1000
"""Command seqs count at least milliseconds of GPS time: seq >= issued_at · SEQ_PER_S [1/s]."""


def next_seq(last: int, now_gps_s: float) -> int:
    """The seq after `last` at GPS time now: one more, or the GPS time in ms if that is larger.

    Anchored to time, seqs from every issuer of a fleet keep growing across restarts and lost counters, and
    a vessel can refuse one that claims to be far in the future (it would lock every later command out)."""
    return max(last + 1, int(now_gps_s * SEQ_PER_S))


def sign_command(command: Command, key: bytes) -> Command:
    mac = hmac.new(key, command.signing_bytes(), hashlib.sha256).hexdigest()
    return command.model_copy(update={"signature": mac})


def verify_command(command: Command, key: bytes) -> bool:
    if command.signature is None:
        return False
    expected = hmac.new(key, command.signing_bytes(), hashlib.sha256).hexdigest()
    return hmac.compare_digest(expected, command.signature)


class AckResult(StrEnum):
    ACCEPTED = "accepted"
    COMPLETED = "completed"
    REJECTED = "rejected"
    FAILED = "failed"


class Ack(WowModel):
    vessel_id: VesselId
    command_seq: int = Field(ge=0, description="seq of the acknowledged command [1]")
    nonce: Nonce
    kind: CommandKind
    result: AckResult
    reason: str | None = Field(default=None, max_length=500)
    gps_time_s: GpsTime
    show_hash: Sha256Hex | None = Field(
        default=None, description="The show the vessel holds after the command"
    )
