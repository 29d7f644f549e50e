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
from wow_proto.timebase import MAX_SHOW_S
from wow_proto.vessel import MAX_FLEET

Floats = Annotated[list[float], Field(max_length=200_000)]
PreviewId = Annotated[
    str, Field(pattern=r"^[0-9a-f]{32}$", description="A packed preview the planner issued")
]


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


class CompileFileOutcome(WowModel):
    """What `wow compile --json` prints: the show file it wrote and the validation report."""

    path: str = Field(max_length=4096, description="The show file written (absolute path)")
    content_hash: Sha256Hex
    size_bytes: int = Field(ge=0, description="Encoded show file size [bytes]")
    vessels: int = Field(ge=0, description="Vessels in the show [1]")
    duration_s: float = Field(ge=0, description="Show length [s; show time]")
    elapsed_s: float = Field(ge=0, description="Compile wall time, audio analysis excluded [s]")
    report: ValidationReport
    warnings: list[str] = Field(default_factory=list, max_length=1000)


class VideoRequest(WowModel):
    """Render a compiled show as a preview video (H.264 + AAC in MP4) for the client."""

    width_px: int = Field(default=1280, ge=320, le=3840, description="Frame width, even [px]")
    height_px: int = Field(default=720, ge=180, le=2160, description="Frame height, even [px]")
    fps: float = Field(default=25.0, ge=1, le=60, description="Frames per second [1/s]")
    title: str = Field(default="", max_length=80, description="Written in the corner of every frame")


class PreviewRequest(WowModel):
    """A fast partial render of a time window for the Studio, decimated."""

    project: Project
    analysis: AudioAnalysis | None = None
    t0_s: float = Field(default=0.0, ge=0, le=1e6, description="Window start [s; show time]")
    t1_s: float | None = Field(
        default=None, ge=0, le=1e6, description="Window end; None = the show's end [s; show time]"
    )
    rate_hz: float = Field(default=10.0, gt=0, le=25, description="Output sample rate [Hz]")
    vessels: list[Annotated[int, Field(ge=0, lt=MAX_FLEET)]] | None = Field(
        default=None, max_length=5000, description="Vessel indices; None = all"
    )
    base_preview_id: PreviewId | None = Field(
        default=None,
        description="The packed preview the client holds. When the planner still has it and the window is "
        "the same, /v1/preview/packed sends only the samples that differ from it",
    )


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


class SampleRun(WowModel):
    """``count`` consecutive samples of a window, from sample index ``first``."""

    first: int = Field(ge=0, description="Index of the run's first sample [1]")
    count: int = Field(ge=1, description="Samples in the run [1]")


class PreviewPacked(WowModel):
    """The same window as ``PreviewResponse``, packed for the Studio: two dense arrays instead of nested
    lists, so a 24-vessel, 5-minute preview encodes and decodes in milliseconds.

    Sample k is at ``t0_s + k / rate_hz`` [s; show time]; vessel j is ``vessel_ids[j]``. The arrays hold the
    samples of ``runs`` in order: every sample for a full preview, and after an edit (``base_preview_id``
    set) only those that differ from that preview, the rest being the base's.
    """

    preview_id: PreviewId
    base_preview_id: PreviewId | None = Field(
        default=None, description="Set when this is a patch: the preview its runs replace samples of"
    )
    t0_s: float = Field(ge=0, description="Time of the first sample [s; show time]")
    rate_hz: float = Field(gt=0, le=25, description="Sample rate [Hz]")
    n_samples: int = Field(ge=0, description="Samples per vessel in the whole window [1]")
    vessel_ids: list[VesselId] = Field(max_length=5000)
    runs: list[SampleRun] = Field(description="The samples the arrays hold, in order, never overlapping")
    motion: PackedArray = Field(
        description="<f4 [run sample, vessel, 4]: east [m; local ENU], north [m; local ENU], heading "
        "[rad; ENU], jet height (0 when the valve is shut) [m]"
    )
    rgb: PackedArray = Field(
        description="<u1 [run sample, vessel, 9]: internal, waterline, submersible zones as r, g, b with "
        "intensity applied [0–255]"
    )
    report: ValidationReport
    warnings: list[str] = Field(default_factory=list)
    elapsed_s: float = Field(ge=0, description="Render time on the server [s]")

    @model_validator(mode="after")
    def _shapes(self) -> PreviewPacked:
        end = 0
        for run in self.runs:
            if run.first < end or run.first + run.count > self.n_samples:
                raise ValueError("runs must be in order, apart, and inside the window")
            end = run.first + run.count
        if self.base_preview_id is None and self.runs != (
            [SampleRun(first=0, count=self.n_samples)] if self.n_samples else []
        ):
            raise ValueError("a full preview (no base_preview_id) holds every sample in one run")
        n, m = sum(r.count for r in self.runs), len(self.vessel_ids)
        if self.motion.shape != [n, m, 4] or self.motion.dtype != "<f4":
            raise ValueError(f"motion must be <f4 [{n}, {m}, 4]")
        if self.rgb.shape != [n, m, 9] or self.rgb.dtype != "<u1":
            raise ValueError(f"rgb must be <u1 [{n}, {m}, 9]")
        return self


class ValidateRequest(WowModel):
    project: Project
    analysis: AudioAnalysis | None = None


MAX_PREVIEW_SAMPLES = 1_000_000
"""Largest vessels × samples one formation or transition preview may ask for [1]: a bounded answer."""


class FormationPreviewRequest(WowModel):
    params: MotionParams
    vessel_count: int = Field(ge=1, le=MAX_FLEET, description="Number of vessels [1]")
    t_s: list[Annotated[float, Field(ge=-MAX_SHOW_S, le=MAX_SHOW_S)]] = Field(
        default_factory=lambda: [0.0], min_length=1, max_length=10_000, description="Clip-relative times [s]"
    )

    @model_validator(mode="after")
    def _bounded(self) -> FormationPreviewRequest:
        if self.vessel_count * len(self.t_s) > MAX_PREVIEW_SAMPLES:
            raise ValueError(f"vessel_count × len(t_s) must be at most {MAX_PREVIEW_SAMPLES}")
        return self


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

    @model_validator(mode="after")
    def _bounded(self) -> TransitionPreviewRequest:
        samples = self.fleet.vessel_count * (self.duration_s + 2.0) * self.rate_hz
        if samples > MAX_PREVIEW_SAMPLES:
            raise ValueError(f"vessels × (duration_s + 2) × rate_hz must be at most {MAX_PREVIEW_SAMPLES}")
        return self


class TransitionPreview(WowModel):
    formation: FormationPreview
    report: ValidationReport
    warnings: list[str] = Field(default_factory=list)


class CsvImportRequest(WowModel):
    """One CSV per vehicle, by file name: rows ``t,x,y[,z]`` [s; show time], [m; local ENU], or a header
    naming t/t_s, x/x_m, y/y_m (and heading_rad)."""

    files: dict[str, Annotated[str, Field(max_length=16_000_000)]] = Field(
        min_length=1, max_length=2000, description="File name → CSV text, one vehicle each"
    )
    fleet: int | None = Field(default=None, ge=1, le=2000, description="Vessels in the fleet [1]")


class ImportedProject(WowModel):
    """A project made from another tool's file: one Motion clip of imported paths."""

    project: Project
    notes: list[str] = Field(default_factory=list, max_length=100, description="What was dropped or assumed")
    music_filename: str | None = Field(
        default=None, max_length=255, description="The music the file carries (upload it to hear the show)"
    )


class ImportFileOutcome(WowModel):
    """What `wow import … --json` prints."""

    project: str = Field(max_length=4096, description="The project file written (absolute path)")
    vessels: int = Field(ge=1, description="Vessels in the project [1]")
    duration_s: float = Field(gt=0, description="Show length [s; show time]")
    music: str | None = Field(default=None, max_length=4096, description="The music written beside it")
    notes: list[str] = Field(default_factory=list, max_length=100)
