"""The planner service's REST contract: compile jobs, previews, validation, formation and transition
previews."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, model_validator

from wow_proto.audio import AudioAnalysis
from wow_proto.base import WowModel
from wow_proto.clips import MotionParams, TransitionParams
from wow_proto.ids import ObjectId, Sha256Hex, VesselId
from wow_proto.project import FleetConfig, Project
from wow_proto.rest import ValidationReport
from wow_proto.show import PackedArray

Floats = Annotated[list[float], Field(max_length=200_000)]


class CompileRequest(WowModel):
    """Compile a project: inline, or by id from the show store. Audio analysis inline, or fetched from the
    audio service by the project's audio reference."""

    project_id: ObjectId | None = None
    project: Project | None = None
    analysis: AudioAnalysis | None = None

    @model_validator(mode="after")
    def _one_source(self) -> CompileRequest:
        if (self.project_id is None) == (self.project is None):
            raise ValueError("give exactly one of project_id and project")
        return self


class CompileOutcome(WowModel):
    """What a finished compile job produced."""

    content_hash: Sha256Hex
    show_id: ObjectId
    size_bytes: int = Field(ge=0, description="Encoded show file size [bytes]")
    report: ValidationReport
    warnings: list[str] = Field(default_factory=list, max_length=1000)
    clips_rendered: int = Field(ge=0, description="Clips rendered (not taken from the cache) [1]")
    elapsed_s: float = Field(ge=0, description="Compile wall time [s]")
    stored_revision: int | None = Field(
        default=None, ge=1, description="Stored in the show store for this project revision [1]"
    )


class PreviewRequest(WowModel):
    """A fast partial render of a time window for the Studio, decimated."""

    project: Project
    analysis: AudioAnalysis | None = None
    t0_s: float = Field(default=0.0, ge=0, description="Window start [s; show time]")
    t1_s: float | None = Field(default=None, description="Window end; None = the show's end [s; show time]")
    rate_hz: float = Field(default=10.0, gt=0, le=25, description="Output sample rate [Hz]")
    vessels: list[int] | None = Field(default=None, max_length=5000, description="Vessel indices; None = all")


class VesselPreview(WowModel):
    vessel_id: VesselId
    x_m: Floats = Field(description="East [m; local ENU]")
    y_m: Floats = Field(description="North [m; local ENU]")
    heading_rad: Floats = Field(description="[rad; ENU]")
    rgb: list[list[list[int]]] = Field(
        description="Per sample, per zone: [r, g, b] with intensity applied [0–255]"
    )
    jet_m: Floats = Field(description="Jet height, 0 when the valve is shut [m]")


class PreviewResponse(WowModel):
    t_s: Floats = Field(description="Sample times [s; show time]")
    vessels: list[VesselPreview]
    report: ValidationReport
    warnings: list[str] = Field(default_factory=list)
    elapsed_s: float = Field(ge=0, description="Render time on the server [s]")


class PreviewPacked(WowModel):
    """The same window as ``PreviewResponse``, packed for the Studio: two dense arrays instead of nested
    lists, so a 24-vessel, 5-minute preview encodes and decodes in milliseconds.

    Sample k is at ``t0_s + k / rate_hz`` [s; show time]; vessel j is ``vessel_ids[j]``.
    """

    t0_s: float = Field(ge=0, description="Time of the first sample [s; show time]")
    rate_hz: float = Field(gt=0, le=25, description="Sample rate [Hz]")
    n_samples: int = Field(ge=0, description="Samples per vessel [1]")
    vessel_ids: list[VesselId] = Field(max_length=5000)
    motion: PackedArray = Field(
        description="<f4 [sample, vessel, 4]: east [m; local ENU], north [m; local ENU], heading [rad; ENU], "
        "jet height (0 when the valve is shut) [m]"
    )
    rgb: PackedArray = Field(
        description="<u1 [sample, vessel, 9]: internal, waterline, submersible zones as r, g, b with "
        "intensity applied [0–255]"
    )
    report: ValidationReport
    warnings: list[str] = Field(default_factory=list)
    elapsed_s: float = Field(ge=0, description="Render time on the server [s]")

    @model_validator(mode="after")
    def _shapes(self) -> PreviewPacked:
        n, m = self.n_samples, len(self.vessel_ids)
        if self.motion.shape != [n, m, 4] or self.motion.dtype != "<f4":
            raise ValueError(f"motion must be <f4 [{n}, {m}, 4]")
        if self.rgb.shape != [n, m, 9] or self.rgb.dtype != "<u1":
            raise ValueError(f"rgb must be <u1 [{n}, {m}, 9]")
        return self


class ValidateRequest(WowModel):
    project: Project
    analysis: AudioAnalysis | None = None


class FormationPreviewRequest(WowModel):
    params: MotionParams
    vessel_count: int = Field(ge=1, le=2000, description="Number of vessels [1]")
    t_s: list[float] = Field(
        default_factory=lambda: [0.0], min_length=1, max_length=10_000, description="Clip-relative times [s]"
    )


class FormationPreview(WowModel):
    t_s: Floats = Field(description="Clip-relative times [s]")
    x_m: list[Floats] = Field(description="Per vessel, per time [m; local ENU]")
    y_m: list[Floats] = Field(description="Per vessel, per time [m; local ENU]")
    heading_rad: list[Floats] = Field(description="Per vessel, per time [rad; ENU]")


class TransitionPreviewRequest(WowModel):
    start: MotionParams
    end: MotionParams
    transition: TransitionParams = Field(default_factory=TransitionParams)
    fleet: FleetConfig
    duration_s: float = Field(gt=0, le=600, description="Transition length [s]")
    rate_hz: float = Field(default=10.0, gt=0, le=25, description="Output rate [Hz]")


class TransitionPreview(WowModel):
    formation: FormationPreview
    report: ValidationReport
    warnings: list[str] = Field(default_factory=list)
