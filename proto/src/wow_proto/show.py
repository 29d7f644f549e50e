"""The show file: everything a vessel executes, versioned and content-addressed.

On disk a show is gzip-compressed JSON of ``ShowFile``. Sample arrays travel as little-endian base64 blobs,
described by ``PackedArray`` so the JSON stays small and loads fast. Motion is sampled pose plus velocity
feedforward at ``motion_rate_hz`` (≥ 10 Hz); lights and jet are sampled at their own rates.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from wow_proto.base import WowModel
from wow_proto.geo import GeoPoint, Polygon
from wow_proto.ids import ObjectId, Sha256Hex, VesselId
from wow_proto.timebase import MAX_SHOW_S
from wow_proto.vessel import VesselConstants

SHOW_FORMAT = "wow-show"
SHOW_FORMAT_VERSION = 1
LIGHT_ZONES = ("internal", "waterline", "submersible")
"""Zone order inside ``lights_rgbi``."""
LIGHT_CHANNELS = ("r", "g", "b", "intensity")
"""Channel order inside ``lights_rgbi``; intensity is scaled 0–255 ↔ 0–1."""

DType = Literal["<f4", "<u1"]
MAX_DIMENSION = 2**31 - 1
"""The longest axis of a packed array [1]."""
_ITEMSIZE: dict[str, int] = {"<f4": 4, "<u1": 1}


class PackedArray(WowModel):
    """A dense little-endian array, row-major."""

    dtype: DType
    shape: list[Annotated[int, Field(ge=0, le=MAX_DIMENSION)]] = Field(
        min_length=1, max_length=3, description="Array shape [1]"
    )
    data: bytes = Field(description="Raw little-endian bytes [bytes; base64]")

    @model_validator(mode="after")
    def _size_matches(self) -> PackedArray:
        if any(n < 0 for n in self.shape):
            raise ValueError("negative dimension")
        expected = math.prod(self.shape) * _ITEMSIZE[self.dtype]
        if len(self.data) != expected:
            raise ValueError(f"data has {len(self.data)} bytes, shape {self.shape} needs {expected}")
        return self


class ShowLimits(WowModel):
    """The limits the show was compiled against, so whoever flies it can check it without the project."""

    max_speed_mps: float = Field(default=0.8, gt=0, le=3, description="Speed limit [m/s]")
    max_yaw_rate_radps: float = Field(default=1.0, gt=0, le=20, description="Yaw-rate limit [rad/s]")
    separation_m: float = Field(default=0.75, gt=0, le=60, description="Centre-to-centre minimum [m]")
    vessel: VesselConstants = Field(default_factory=VesselConstants, description="The hull it was fitted to")


class ShowHeader(WowModel):
    format: Literal["wow-show"] = "wow-show"
    format_version: Literal[1] = Field(default=1, description="Show file format version [1]")
    show_id: ObjectId
    content_hash: Sha256Hex | Literal[""] = Field(
        default="", description="sha256 of the canonical JSON with this field empty"
    )
    vessel_ids: list[VesselId] = Field(min_length=1, max_length=5000)
    origin: GeoPoint
    area: Polygon
    duration_s: float = Field(gt=0, le=MAX_SHOW_S, description="Show length [s; show time]")
    motion_rate_hz: float = Field(ge=10, le=100, description="Motion sample rate [Hz]")
    light_rate_hz: float = Field(ge=1, le=100, description="Light sample rate [Hz]")
    jet_rate_hz: float = Field(ge=1, le=100, description="Jet sample rate [Hz]")
    audio_hash: Sha256Hex | None = None
    project_id: ObjectId | None = None
    project_revision: int | None = Field(default=None, ge=0, description="Project revision compiled [1]")
    compiler_version: str = Field(default="", max_length=64)
    limits: ShowLimits | None = Field(default=None, description="None: an older show; the defaults apply")

    @model_validator(mode="after")
    def _unique_vessels(self) -> ShowHeader:
        if len(set(self.vessel_ids)) != len(self.vessel_ids):
            raise ValueError("vessel_ids must be unique")
        return self

    def samples(self, rate_hz: float) -> int:
        """Number of samples at a rate, both ends included."""
        return round(self.duration_s * rate_hz) + 1


class VesselTrack(WowModel):
    """One vessel's part of the show. Each motion array has shape [n_motion]."""

    vessel_id: VesselId
    x_m: PackedArray = Field(description="East position [m; local ENU], float32")
    y_m: PackedArray = Field(description="North position [m; local ENU], float32")
    heading_rad: PackedArray = Field(description="Heading, unwrapped [rad; ENU, CCW from east], float32")
    vx_mps: PackedArray = Field(description="Velocity feedforward east [m/s; local ENU], float32")
    vy_mps: PackedArray = Field(description="Velocity feedforward north [m/s; local ENU], float32")
    yaw_rate_radps: PackedArray = Field(description="Yaw-rate feedforward [rad/s], float32")
    lights_rgbi: PackedArray = Field(description="Zones × (r, g, b, intensity), shape [n_light, 3, 4], uint8")
    jet_height_m: PackedArray = Field(description="Jet height [m], shape [n_jet], float32")
    jet_on: PackedArray = Field(description="Jet valve open [bool as uint8], shape [n_jet]")


class ShowFile(WowModel):
    header: ShowHeader
    vessels: list[VesselTrack]

    @model_validator(mode="after")
    def _tracks_match_header(self) -> ShowFile:
        ids = [v.vessel_id for v in self.vessels]
        if ids != list(self.header.vessel_ids):
            raise ValueError("vessels must appear in header.vessel_ids order, one track each")
        n_motion = self.header.samples(self.header.motion_rate_hz)
        n_light = self.header.samples(self.header.light_rate_hz)
        n_jet = self.header.samples(self.header.jet_rate_hz)
        for track in self.vessels:
            _check_track(track, n_motion, n_light, n_jet)
        return self


def _check_track(track: VesselTrack, n_motion: int, n_light: int, n_jet: int) -> None:
    motion = (track.x_m, track.y_m, track.heading_rad, track.vx_mps, track.vy_mps, track.yaw_rate_radps)
    for arr in motion:
        if arr.dtype != "<f4" or arr.shape != [n_motion]:
            raise ValueError(f"{track.vessel_id}: motion arrays must be float32 [{n_motion}]")
    if track.lights_rgbi.dtype != "<u1" or track.lights_rgbi.shape != [n_light, 3, 4]:
        raise ValueError(f"{track.vessel_id}: lights_rgbi must be uint8 [{n_light}, 3, 4]")
    if track.jet_height_m.dtype != "<f4" or track.jet_height_m.shape != [n_jet]:
        raise ValueError(f"{track.vessel_id}: jet_height_m must be float32 [{n_jet}]")
    if track.jet_on.dtype != "<u1" or track.jet_on.shape != [n_jet]:
        raise ValueError(f"{track.vessel_id}: jet_on must be uint8 [{n_jet}]")
