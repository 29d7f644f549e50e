"""The project (timeline) document the Studio edits and the compiler reads."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from wow_proto.audio import MAX_SAMPLE_RATE_HZ
from wow_proto.base import WowModel
from wow_proto.clips import IntensityParams, JetParams, LightParams, MotionParams, TransitionParams
from wow_proto.geo import GeoPoint, Polygon
from wow_proto.grid import MAX_TRACK_TIME_S, GridMap
from wow_proto.ids import ObjectId, Sha256Hex
from wow_proto.timebase import MAX_SHOW_S
from wow_proto.vessel import MAX_FLEET, REFERENCE_VESSEL, VesselConstants

PROJECT_SCHEMA_VERSION = 1
TRACK_NAMES = ("motion", "transition", "light", "jet", "intensity")


class FleetLimits(WowModel):
    max_speed_mps: float = Field(default=0.8, gt=0, le=3, description="Speed limit [m/s]")
    max_accel_mps2: float | None = Field(
        default=None, gt=0, le=20, description="Acceleration limit; None derives it from the vessel [m/s²]"
    )
    max_yaw_rate_radps: float = Field(default=1.0, gt=0, le=20, description="Yaw-rate limit [rad/s]")
    area_margin_m: float = Field(
        default=1.0, ge=0, le=1000, description="Keep-in margin inside the show area [m]"
    )
    safety_buffer_m: float = Field(
        default=0.25, ge=0, le=50, description="Clearance added to the hull diameter [m]"
    )


MAX_JET_HEIGHT_M = 20.0
"""The highest calibrated column [m]: a nozzle's table may reach past the 6 m a clip asks for."""
MAX_JET_RISE_S = 10.0
"""The slowest calibrated rise [s]."""


class JetCalibration(WowModel):
    """How long one nozzle's column takes to stand at a height after the command: the pump's latency plus
    the water's flight to the top (about √(2h/g) for a free jet), measured at the dock."""

    heights_m: list[Annotated[float, Field(ge=0, le=MAX_JET_HEIGHT_M)]] = Field(
        default_factory=lambda: [0.0, 1.0, 2.0, 4.0, 6.0], min_length=2, max_length=32, description="[m]"
    )
    rise_s: list[Annotated[float, Field(ge=0, le=MAX_JET_RISE_S)]] = Field(
        default_factory=lambda: [0.15, 0.6, 0.79, 1.05, 1.26],
        min_length=2,
        max_length=32,
        description="Command-to-height time at each height [s]",
    )

    @model_validator(mode="after")
    def _table(self) -> JetCalibration:
        if len(self.heights_m) != len(self.rise_s):
            raise ValueError("jet calibration needs one rise time per height")
        if any(b <= a for a, b in zip(self.heights_m, self.heights_m[1:], strict=False)):
            raise ValueError("jet calibration heights must increase")
        if any(not 0 <= r <= 10 for r in self.rise_s):
            raise ValueError("jet rise times must lie in 0–10 s")
        return self


class EffectTiming(WowModel):
    """What the compiler advances effects by, so that they peak on the beat the audience hears."""

    jet: JetCalibration = Field(default_factory=JetCalibration)
    nozzles: dict[str, JetCalibration] = Field(
        default_factory=dict, max_length=2000, description="Per-vessel calibration by vessel id (vessel-01 …)"
    )
    light_latency_s: float = Field(default=0.03, ge=0, le=2, description="Command to full light [s]")
    audience_from_speakers_m: float = Field(
        default=0.0,
        ge=0,
        le=2000,
        description="Audience's distance from the speakers: sound reaches them this late, so lights and jets "
        "are delayed by it at 343 m/s [m]",
    )


class FleetConfig(WowModel):
    vessel_count: int = Field(ge=1, le=MAX_FLEET, description="Number of vessels [1]")
    hull_diameter_m: float = Field(default=0.5, gt=0, le=5, description="Hull diameter [m]")
    area: Polygon = Field(default_factory=lambda: Polygon.rectangle(60.0, 40.0))
    origin: GeoPoint = Field(default_factory=lambda: GeoPoint(lat_deg=47.3667, lon_deg=8.5500))
    limits: FleetLimits = Field(default_factory=FleetLimits)
    vessel: VesselConstants = Field(default_factory=lambda: REFERENCE_VESSEL)
    effects: EffectTiming = Field(default_factory=EffectTiming)

    @property
    def separation_m(self) -> float:
        """Required centre-to-centre distance: hull plus buffer [m]."""
        return self.hull_diameter_m + self.limits.safety_buffer_m


class AudioRef(WowModel):
    audio_id: Sha256Hex
    filename: str = Field(default="", max_length=255)
    duration_s: float | None = Field(default=None, gt=0, le=MAX_TRACK_TIME_S, description="Track length [s]")
    sample_rate_hz: int | None = Field(
        default=None, gt=0, le=MAX_SAMPLE_RATE_HZ, description="Native sample rate [Hz]"
    )
    offset_s: float = Field(
        default=0.0, ge=-86_400, le=86_400, description="Show time at which the track starts [s; show time]"
    )
    grid: GridMap | None = Field(
        default=None,
        description="The artist's beat grid; None uses the analysis. Never overwritten by a re-analysis",
    )


class ClipBase(WowModel):
    id: ObjectId
    start_s: float = Field(ge=0, le=MAX_SHOW_S, description="Clip start [s; show time]")
    duration_s: float = Field(gt=0, le=MAX_SHOW_S, description="Clip length [s]")
    label: str = Field(default="", max_length=120)
    muted: bool = False
    layer: int = Field(default=0, ge=0, le=15, description="Stacking order inside the track; higher wins [1]")

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s


class MotionClip(ClipBase):
    type: Literal["motion"] = "motion"
    params: MotionParams = Field(default_factory=MotionParams)


class TransitionClip(ClipBase):
    type: Literal["transition"] = "transition"
    params: TransitionParams = Field(default_factory=TransitionParams)


class LightClip(ClipBase):
    type: Literal["light"] = "light"
    params: LightParams = Field(default_factory=LightParams)


class JetClip(ClipBase):
    type: Literal["jet"] = "jet"
    params: JetParams = Field(default_factory=JetParams)


class IntensityClip(ClipBase):
    type: Literal["intensity"] = "intensity"
    params: IntensityParams = Field(default_factory=IntensityParams)


Clip = Annotated[
    MotionClip | TransitionClip | LightClip | JetClip | IntensityClip, Field(discriminator="type")
]


class Tracks(WowModel):
    motion: list[MotionClip] = Field(default_factory=list, max_length=10_000)
    transition: list[TransitionClip] = Field(default_factory=list, max_length=10_000)
    light: list[LightClip] = Field(default_factory=list, max_length=10_000)
    jet: list[JetClip] = Field(default_factory=list, max_length=10_000)
    intensity: list[IntensityClip] = Field(default_factory=list, max_length=10_000)

    def all_clips(self) -> list[MotionClip | TransitionClip | LightClip | JetClip | IntensityClip]:
        return [*self.motion, *self.transition, *self.light, *self.jet, *self.intensity]


class Marker(WowModel):
    t_s: float = Field(ge=0, le=MAX_SHOW_S, description="Marker time [s; show time]")
    label: str = Field(default="", max_length=120)


class Project(WowModel):
    schema_version: Literal[1] = Field(default=1, description="Project document schema version [1]")
    id: ObjectId
    name: str = Field(min_length=1, max_length=200)
    duration_s: float = Field(gt=0, le=MAX_SHOW_S, description="Show length [s; show time]")
    fleet: FleetConfig
    audio: AudioRef | None = None
    tracks: Tracks = Field(default_factory=Tracks)
    markers: list[Marker] = Field(default_factory=list, max_length=10_000)

    @model_validator(mode="after")
    def _clips_sane(self) -> Project:
        ids = [c.id for c in self.tracks.all_clips()]
        if len(set(ids)) != len(ids):
            raise ValueError("clip ids must be unique across tracks")
        for clip in self.tracks.all_clips():
            if clip.end_s > self.duration_s + 1e-9:
                raise ValueError(
                    f"clip {clip.id} ends at {clip.end_s:.3f} s, after the show ({self.duration_s} s)"
                )
        return self
