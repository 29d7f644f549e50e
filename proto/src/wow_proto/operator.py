"""The operator service's REST contract: signed commands to a vessel or the fleet, their acks, the audit."""

from __future__ import annotations

import math
from datetime import datetime
from typing import Literal

from pydantic import Field

from wow_proto.base import WowModel
from wow_proto.commands import Ack, AckResult, Command, CommandArgs
from wow_proto.geo import LOCAL_EXTENT_M
from wow_proto.ids import Nonce, Sha256Hex, VesselId
from wow_proto.store import SimValidation
from wow_proto.timebase import GpsTime
from wow_proto.vessel import MAX_FLEET

FRAME_DIAGONAL_M = 2 * math.sqrt(2) * LOCAL_EXTENT_M
"""No two points of the local frame are further apart [m]: a tolerance of this accepts every pairing."""


class CommandRequest(WowModel):
    """What the operator asks; the service signs it, numbers it and stamps it with GPS time."""

    vessel_id: VesselId | None = Field(default=None, description="One vessel; None sends to the whole fleet")
    args: CommandArgs
    lifetime_s: float = Field(
        default=10.0,
        ge=0.5,
        le=120.0,
        description="How long the command stays valid, counted on GPS time [s]",
    )


AnswerState = Literal["acked", "rejected", "failed", "no_answer"]
_ANSWER_STATE: dict[AckResult, AnswerState] = {
    AckResult.ACCEPTED: "acked",
    AckResult.COMPLETED: "acked",
    AckResult.REJECTED: "rejected",
    AckResult.FAILED: "failed",
}


class VesselOutcome(WowModel):
    """How one targeted vessel answered a command (its latest ack), or that it did not."""

    vessel_id: VesselId
    state: AnswerState
    result: AckResult | None = None
    reason: str | None = Field(default=None, max_length=500)


class CommandRecord(WowModel):
    command: Command
    acks: list[Ack] = Field(default_factory=list)
    targets: list[VesselId] = Field(
        default_factory=list,
        max_length=MAX_FLEET,
        description="Who should answer: the vessel, or for a fleet command the vessels online when sent",
    )
    delivered: bool | None = Field(
        default=None, description="The broker confirmed it took the command (None: not known yet)"
    )

    @property
    def complete(self) -> bool:
        """Every target has answered (with anything)."""
        answered = {a.vessel_id for a in self.acks}
        return bool(self.targets) and answered >= set(self.targets)

    def vessel_outcomes(self) -> list[VesselOutcome]:
        """One per target (and per other vessel that answered), from each vessel's latest ack."""
        latest: dict[str, Ack] = {}
        for ack in self.acks:
            latest[ack.vessel_id] = ack
        out = []
        for vid in [*self.targets, *(v for v in latest if v not in self.targets)]:
            last = latest.get(vid)
            if last is None:
                out.append(VesselOutcome(vessel_id=vid, state="no_answer"))
                continue
            state = _ANSWER_STATE[last.result]
            out.append(VesselOutcome(vessel_id=vid, state=state, result=last.result, reason=last.reason))
        return out


class CommandReport(CommandRecord):
    """A command, its acks and, per targeted vessel, how it answered: what POST /v1/commands returns."""

    outcomes: list[VesselOutcome] = Field(default_factory=list, max_length=MAX_FLEET)

    @classmethod
    def of(cls, record: CommandRecord) -> CommandReport:
        return cls(**dict(record), outcomes=record.vessel_outcomes())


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
    x_m: float = Field(ge=-LOCAL_EXTENT_M, le=LOCAL_EXTENT_M, description="East [m; local ENU]")
    y_m: float = Field(ge=-LOCAL_EXTENT_M, le=LOCAL_EXTENT_M, description="North [m; local ENU]")


class AssignRequest(WowModel):
    """Which physical vessel flies which show slot: vessels where they are, slots at the show's first pose.
    At most MAX_FLEET of each: the work is bounded by what a fleet can be."""

    vessels: list[Position] = Field(min_length=1, max_length=MAX_FLEET)
    slots: list[Position] = Field(min_length=1, max_length=MAX_FLEET)
    method: Literal["greedy", "lsap", "capt"] = Field(
        default="greedy",
        description="greedy nearest first; lsap: least total distance; capt: least total squared distance, "
        "whose straight synchronised paths keep hulls apart (go_to_start)",
    )
    tolerance_m: float = Field(
        default=5.0, gt=0, le=FRAME_DIAGONAL_M, description="Farthest a vessel may be from its slot [m]"
    )


class Pairing(WowModel):
    vessel_id: str = Field(max_length=64)
    slot_id: str = Field(max_length=64)
    distance_m: float = Field(ge=0, description="Vessel to slot [m]")


class Assignment(WowModel):
    pairs: list[Pairing]
    unassigned_vessels: list[str]
    unfilled_slots: list[str]
    total_m: float = Field(ge=0, description="Sum of the pairs' distances [m]")


# ---- the show flow: upload, SITL validation, preflight, start ----------------------------------------


class UploadRequest(WowModel):
    """Load a stored show onto the fleet: each vessel fetches it from the show store and acks its hash."""

    content_hash: Sha256Hex
    pairs: list[Pairing] | None = Field(
        default=None,
        max_length=MAX_FLEET,
        description="Vessel → slot (from /v1/assign); None assigns here, by ``method``",
    )
    method: Literal["capt", "identity"] = Field(
        default="capt",
        description="Without pairs: capt pairs the vessels online now with slots by least squared distance "
        "to the first poses; identity flies each slot with the vessel of the same id",
    )
    wait_s: float = Field(default=30.0, ge=0, le=300, description="How long to wait for the acks [s]")


class VesselUpload(WowModel):
    vessel_id: VesselId
    slot_id: VesselId
    result: str | None = Field(default=None, max_length=16, description="The vessel's last ack result")
    reason: str | None = Field(default=None, max_length=500)
    show_hash: Sha256Hex | None = Field(default=None, description="What the vessel says it holds")
    ok: bool


class UploadReport(WowModel):
    content_hash: Sha256Hex
    ok: bool = Field(description="Every vessel acked the show with the right hash")
    vessels: list[VesselUpload]


class SimJobRequest(WowModel):
    """Fly a stored show in SITL, the whole fleet, under one scenario; the report is stored with the show."""

    content_hash: Sha256Hex
    scenario: str = Field(default="lake-moderate", pattern=r"^[a-z][a-z0-9-]{0,63}$")
    seed: int = Field(default=0, ge=0, description="Simulation random seed [1]")
    max_deviation_m: float = Field(default=0.5, gt=0, le=10, description="Pass limit on any vessel [m]")
    min_separation_m: float | None = Field(
        default=None, gt=0, le=50, description="Pass limit, centre to centre; None = the project's [m]"
    )


class SimJob(WowModel):
    job_id: str = Field(pattern=r"^[0-9a-f]{16}$")
    request: SimJobRequest
    state: Literal["queued", "running", "done", "failed"]
    error: str | None = Field(default=None, max_length=2000)
    result: SimValidation | None = None


class ToStartRequest(WowModel):
    """Send every uploaded vessel to its slot's first pose, all leaving and arriving together."""

    content_hash: Sha256Hex
    max_speed_mps: float = Field(default=0.3, gt=0, le=0.8, description="Peak transit speed [m/s]")
    lead_s: float = Field(default=2.0, ge=0.5, le=60, description="From now to the departure [s]")


class ToStartReport(WowModel):
    content_hash: Sha256Hex
    depart_gps_time_s: GpsTime
    arrive_gps_time_s: GpsTime
    longest_m: float = Field(ge=0, description="The longest transit [m]")
    accepted: list[VesselId] = Field(description="Vessels that took the transit")
    refused: list[VesselId] = Field(default_factory=list, description="Vessels that did not")


class PreflightLimits(WowModel):
    start_tolerance_m: float = Field(default=3.0, gt=0, description="Farthest from the first pose [m]")
    min_battery_soc: float = Field(default=0.5, ge=0, le=1, description="Least state of charge [1; 0–1]")
    max_telemetry_age_s: float = Field(default=2.0, gt=0, description="Oldest acceptable sample [s]")


class PreflightRequest(WowModel):
    content_hash: Sha256Hex
    limits: PreflightLimits = Field(default_factory=PreflightLimits)


class PreflightCheck(WowModel):
    name: str = Field(max_length=32, description="show-sim, online, show-hash, clock, position, battery, …")
    vessel_id: str | None = Field(default=None, max_length=64, description="None for a show-wide check")
    ok: bool
    detail: str = Field(max_length=500)


class PreflightReport(WowModel):
    content_hash: Sha256Hex
    ok: bool
    checked_at_gps_s: GpsTime
    checks: list[PreflightCheck]

    @property
    def failures(self) -> list[PreflightCheck]:
        return [c for c in self.checks if not c.ok]


class StartRequest(WowModel):
    """Arm the fleet and start it at a shared GPS time, after a preflight that must pass."""

    content_hash: Sha256Hex
    countdown_s: float = Field(default=10.0, ge=3, le=600, description="From now to the start [s]")
    limits: PreflightLimits = Field(default_factory=PreflightLimits)


class StartReport(WowModel):
    content_hash: Sha256Hex
    start_gps_time_s: GpsTime
    countdown_s: float = Field(description="From the answer to the start [s]")
    preflight: PreflightReport
    armed: list[VesselId]
    accepted: list[VesselId] = Field(description="Vessels that accepted the start time")


FlowStepName = Literal["upload", "sim", "to-start", "preflight", "start", "command"]
NextAction = Literal[
    "upload", "reupload", "sim", "to-start", "preflight", "start", "hold", "resume", "abort", "rts"
]


class FlowStep(WowModel):
    """One step of the show flow as the operator service saw it end: the Live panel's message log."""

    step: FlowStepName
    at_gps_s: GpsTime
    ok: bool
    who: str = Field(max_length=64)
    summary: str = Field(max_length=2000, description="What came of it, with every refusal's reason")
    content_hash: Sha256Hex | None = None


class NextStep(WowModel):
    """What the operator can do now, and why that and not something else."""

    action: NextAction
    label: str = Field(max_length=64)
    why: str = Field(max_length=500)


class LiveState(WowModel):
    """The show flow as the fleet and the operator service know it: what a Studio shows on load, so a reload
    (or a second operator's browser) sees the truth rather than a blank panel."""

    content_hash: Sha256Hex | None = Field(default=None, description="The show last uploaded")
    upload: UploadReport | None = None
    sim: SimValidation | None = Field(default=None, description="The latest SITL verdict of that show")
    to_start: ToStartReport | None = None
    start: StartReport | None = None
    modes: dict[VesselId, str] = Field(
        default_factory=dict, description="Each vessel's mode as telemetry last heard it (VesselMode values)"
    )
    next_steps: list[NextStep] = Field(default_factory=list, max_length=20)
    log: list[FlowStep] = Field(default_factory=list, max_length=200, description="Newest first")
