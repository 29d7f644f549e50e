"""The show store's REST contract: projects with revision history, and immutable, content-addressed shows."""

from __future__ import annotations

from datetime import datetime
from typing import Literal

from pydantic import Field

from wow_proto.base import WowModel
from wow_proto.flight import FlightFigures
from wow_proto.ids import ObjectId, Sha256Hex
from wow_proto.rest import ValidationReport


class ProjectSummary(WowModel):
    id: ObjectId
    name: str = Field(max_length=200)
    revision: int = Field(ge=1, description="Current revision [1]")
    updated_at: datetime
    audio_id: Sha256Hex | None = None


class ProjectList(WowModel):
    projects: list[ProjectSummary]


class RevisionInfo(WowModel):
    revision: int = Field(ge=1, description="Revision number [1]")
    saved_at: datetime
    name: str = Field(max_length=200)


class RevisionList(WowModel):
    project_id: ObjectId
    revisions: list[RevisionInfo]


class SimVesselScore(WowModel):
    vessel_id: str = Field(max_length=64)
    pos_rmse_m: float = Field(ge=0, description="Ground-truth position RMSE against the show [m]")
    max_pos_err_m: float = Field(ge=0, description="Largest ground-truth position error [m]")


class SimValidation(WowModel):
    """A SITL flight of the whole show by the whole fleet, under one scenario: what preflight requires."""

    scenario: str = Field(max_length=64)
    seed: int = Field(ge=0, description="Simulation random seed [1]")
    vessels: int = Field(ge=1, description="Vessels flown [1]")
    show_s: float = Field(ge=0, description="Show seconds flown [s; show time]")
    pos_rmse_m: float = Field(ge=0, description="Fleet ground-truth position RMSE [m]")
    heading_rmse_deg: float = Field(ge=0, description="Fleet ground-truth heading RMSE [deg]")
    max_deviation_m: float = Field(ge=0, description="Largest ground-truth position error of any vessel [m]")
    min_separation_m: float | None = Field(
        ge=0,
        description="Closest ground-truth approach, centre to centre; none for a one-vessel show [m]",
    )
    max_deviation_limit_m: float = Field(gt=0, description="Passing needs max_deviation_m at most this [m]")
    min_separation_limit_m: float = Field(
        gt=0, description="Passing needs min_separation_m at least this [m]"
    )
    passed: bool
    reasons: list[str] = Field(default_factory=list, max_length=100, description="Why it failed")
    ran_at: datetime
    wall_s: float = Field(ge=0, description="Wall time of the simulation [s]")
    planned: FlightFigures | None = Field(
        default=None, description="The show's own figures on its flown curve, as compile reports them"
    )
    per_vessel: list[SimVesselScore] = Field(default_factory=list, max_length=5000)

    @property
    def closest_approach(self) -> str:
        """min_separation_m for a person to read: "1.23 m", or why there is none."""
        return "none (one vessel)" if self.min_separation_m is None else f"{self.min_separation_m:.2f} m"


class StoredShow(WowModel):
    """An immutable show: the file by content hash, the project revision it was compiled from, its report."""

    content_hash: Sha256Hex
    show_id: ObjectId
    project_id: ObjectId
    project_revision: int = Field(ge=1, description="The project revision it was compiled from [1]")
    size_bytes: int = Field(gt=0, description="Show file size [bytes]")
    stored_at: datetime
    report: ValidationReport | None = None
    sim: SimValidation | None = Field(default=None, description="The latest SITL validation, if any")


class ShowList(WowModel):
    shows: list[StoredShow]


class ShowUpload(WowModel):
    """A compiled show handed to the store, with the project revision it came from and its validation."""

    project_revision: int = Field(ge=1, description="The project revision it was compiled from [1]")
    show: bytes = Field(description="The show file (gzip'd canonical JSON) [bytes; base64]")
    report: ValidationReport | None = None


BUNDLE_FORMAT = "wow-bundle"


class BundleManifest(WowModel):
    """manifest.json of a project bundle (a zip with project.json, audio/<id>, shows/<hash>.wowshow)."""

    format: Literal["wow-bundle"] = "wow-bundle"
    format_version: Literal[1] = Field(default=1, description="Bundle format version [1]")
    project_id: ObjectId
    project_revision: int = Field(ge=1, description="The exported revision [1]")
    audio_id: Sha256Hex | None = Field(default=None, description="The master audio, when the bundle has it")
    shows: list[Sha256Hex] = Field(default_factory=list, max_length=1000)
    exported_at: datetime
