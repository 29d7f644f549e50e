"""Clip parameters for the five timeline tracks.

Each clip type has its own parameter model; the Studio generates its floating panel from their JSON Schemas.
Parameters named in a clip's ``curves`` are animated over the clip by keyframes.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from wow_proto.base import WowModel
from wow_proto.curves import MAX_PARAM_VALUE, Curve
from wow_proto.geo import LOCAL_EXTENT_M, MAX_ANGLE_RAD
from wow_proto.timebase import MAX_SHOW_S
from wow_proto.vessel import MAX_FLEET

MAX_TIME_CONSTANT_S = 600.0
"""The longest smoothing, attack, release, decay or lead a clip may ask for [s]."""
MAX_BAND_HZ = 96_000.0
"""The highest band edge [Hz]: the Nyquist frequency of a 192 kHz master."""
MAX_SEED = 2**32 - 1
"""The largest random seed [1]: one every client's number type holds exactly."""
Param = Annotated[float, Field(ge=-MAX_PARAM_VALUE, le=MAX_PARAM_VALUE)]
Coordinate = Annotated[float, Field(ge=-LOCAL_EXTENT_M, le=LOCAL_EXTENT_M)]
"""[m; local ENU]"""
Angle = Annotated[float, Field(ge=-MAX_ANGLE_RAD, le=MAX_ANGLE_RAD)]
"""[rad]"""

Color = Annotated[str, Field(pattern=r"^#[0-9a-fA-F]{6}$", description="sRGB colour as #rrggbb")]
ZoneName = Literal["internal", "waterline", "submersible"]
ALL_ZONES: tuple[ZoneName, ...] = ("internal", "waterline", "submersible")
BandName = Literal["sub_bass", "bass", "low_mids", "midrange", "high_mids", "presence", "air"]
BANDS_HZ: dict[str, tuple[float, float]] = {
    "sub_bass": (20.0, 60.0),
    "bass": (60.0, 250.0),
    "low_mids": (250.0, 500.0),
    "midrange": (500.0, 2000.0),
    "high_mids": (2000.0, 4000.0),
    "presence": (4000.0, 6000.0),
    "air": (6000.0, 20000.0),
}
"""The seven perceptual bands [Hz]: analysed by the audio service, read by the compiler."""


# ---- Motion ---------------------------------------------------------------------------------------------
class CircleShape(WowModel):
    kind: Literal["circle"] = "circle"


class EllipseShape(WowModel):
    kind: Literal["ellipse"] = "ellipse"
    minor_ratio: float = Field(default=0.5, gt=0, le=1, description="Minor over major axis [1]")


class LineShape(WowModel):
    kind: Literal["line"] = "line"


class ArcShape(WowModel):
    kind: Literal["arc"] = "arc"
    sweep_rad: float = Field(
        default=3.141592653589793, gt=0, lt=6.283185307179586, description="Arc sweep [rad]"
    )


class PolygonShape(WowModel):
    kind: Literal["polygon"] = "polygon"
    sides: int = Field(default=6, ge=3, le=64, description="Number of sides [1]")


class StarShape(WowModel):
    kind: Literal["star"] = "star"
    points: int = Field(default=5, ge=3, le=32, description="Number of star points [1]")
    inner_ratio: float = Field(default=0.45, gt=0, lt=1, description="Inner over outer radius [1]")


class GridShape(WowModel):
    kind: Literal["grid"] = "grid"
    rows: int = Field(default=4, ge=1, le=200, description="Rows [1]")
    cols: int = Field(default=6, ge=1, le=200, description="Columns [1]")


class SpiralShape(WowModel):
    kind: Literal["spiral"] = "spiral"
    turns: float = Field(default=2.0, gt=0, le=20, description="Number of turns [1]")
    inner_ratio: float = Field(default=0.15, ge=0, lt=1, description="Start radius over end radius [1]")


class HeartShape(WowModel):
    kind: Literal["heart"] = "heart"


class FigureEightShape(WowModel):
    kind: Literal["figure-eight"] = "figure-eight"


class SvgShape(WowModel):
    kind: Literal["svg"] = "svg"
    path_d: str = Field(min_length=1, max_length=200_000, description="SVG path data (the d attribute)")


MAX_PATH_KEYS = 100_000
"""Keys in one vessel's imported path: a 2-hour show at 10 Hz, with room to spare [1]."""


class VesselPath(WowModel):
    """One vessel's path, keyed by time, as another tool (Skybrush, a CSV per vehicle) planned it."""

    t_s: list[Annotated[float, Field(ge=0, le=MAX_SHOW_S)]] = Field(
        min_length=1,
        max_length=MAX_PATH_KEYS,
        description="Key times, strictly increasing [s; from the clip's start]",
    )
    x_m: list[Coordinate] = Field(
        min_length=1, max_length=MAX_PATH_KEYS, description="East at each key [m; local ENU]"
    )
    y_m: list[Coordinate] = Field(
        min_length=1, max_length=MAX_PATH_KEYS, description="North at each key [m; local ENU]"
    )
    heading_rad: list[Angle] | None = Field(
        default=None,
        max_length=MAX_PATH_KEYS,
        description="Heading at each key [rad; ENU]; None: the clip's heading mode",
    )

    @model_validator(mode="after")
    def _keys(self) -> VesselPath:
        n = len(self.t_s)
        if (
            len(self.x_m) != n
            or len(self.y_m) != n
            or (self.heading_rad is not None and len(self.heading_rad) != n)
        ):
            raise ValueError("a path needs as many x_m, y_m (and heading_rad) values as key times")
        for k in range(1, n):
            if self.t_s[k] <= self.t_s[k - 1]:
                raise ValueError(
                    f"a path's key times must increase (key {k}, {self.t_s[k]} s, "
                    f"follows {self.t_s[k - 1]} s)"
                )
        return self


class PathsShape(WowModel):
    """Imported paths, one per vessel in fleet order: the clip plays them as they are, moved by the clip's
    x_m/y_m and turned by its rotation_rad about the origin; size, aspect and phase do not apply. Between
    keys the path is a cubic spline (smooth velocity and acceleration); it holds its first and last key."""

    kind: Literal["paths"] = "paths"
    paths: list[VesselPath] = Field(min_length=1, max_length=2000)
    source: str = Field(default="", max_length=255, description="Where the paths came from (a file name)")


Shape = Annotated[
    CircleShape
    | EllipseShape
    | LineShape
    | ArcShape
    | PolygonShape
    | StarShape
    | GridShape
    | SpiralShape
    | HeartShape
    | FigureEightShape
    | SvgShape
    | PathsShape,
    Field(discriminator="kind"),
]

HeadingMode = Literal["fixed", "tangent", "outward", "inward"]
AudioFeature = Literal["rms", "onset_strength", "spectral_centroid", "band"]
TriggerKind = Literal["beats", "downbeats", "tatums", "onsets", "band_peaks"]
"""tatums: every beat and the points that divide it (a quarter's eighths, the three eighths of a 6/8 beat)."""


class FeatureSource(WowModel):
    """A continuous audio feature, normalised to [0, 1]."""

    kind: Literal["feature"] = "feature"
    feature: AudioFeature = "rms"
    band: BandName | None = None
    lo_hz: float | None = Field(default=None, gt=0, le=MAX_BAND_HZ, description="Custom band lower edge [Hz]")
    hi_hz: float | None = Field(default=None, gt=0, le=MAX_BAND_HZ, description="Custom band upper edge [Hz]")


class TriggerSource(WowModel):
    """Discrete audio events: beats, onsets or band peaks."""

    kind: Literal["trigger"] = "trigger"
    trigger: TriggerKind = "beats"
    band: BandName | None = None
    lo_hz: float | None = Field(default=None, gt=0, le=MAX_BAND_HZ, description="Custom band lower edge [Hz]")
    hi_hz: float | None = Field(default=None, gt=0, le=MAX_BAND_HZ, description="Custom band upper edge [Hz]")
    height: float | None = Field(default=None, ge=0, le=1, description="Minimum peak height [1; 0–1]")
    distance_s: float | None = Field(
        default=None, gt=0, le=MAX_TIME_CONSTANT_S, description="Minimum time between peaks [s]"
    )
    prominence: float | None = Field(default=None, ge=0, le=1, description="Minimum peak prominence [1; 0–1]")


AudioSource = Annotated[FeatureSource | TriggerSource, Field(discriminator="kind")]
MotionTarget = Literal["scale", "rotation", "phase", "x", "y"]


class MotionModulator(WowModel):
    """Audio-reactive motion: a formation parameter driven by a feature or stepped by triggers."""

    target: MotionTarget
    source: AudioSource
    depth: float = Field(
        ge=-MAX_PARAM_VALUE,
        le=MAX_PARAM_VALUE,
        description="Feature 1.0 adds this much, or each trigger steps by it [param unit]",
    )
    smoothing_s: float = Field(
        default=0.2, ge=0, le=MAX_TIME_CONSTANT_S, description="Smoothing time constant [s]"
    )


class MotionParams(WowModel):
    shape: Shape = Field(default_factory=CircleShape)
    x_m: float = Field(
        default=0.0,
        ge=-LOCAL_EXTENT_M,
        le=LOCAL_EXTENT_M,
        description="Bounding-box centre east [m; local ENU]",
    )
    y_m: float = Field(
        default=0.0,
        ge=-LOCAL_EXTENT_M,
        le=LOCAL_EXTENT_M,
        description="Bounding-box centre north [m; local ENU]",
    )
    rotation_rad: float = Field(
        default=0.0, ge=-MAX_ANGLE_RAD, le=MAX_ANGLE_RAD, description="Rotation θ, counter-clockwise [rad]"
    )
    scale_m: float = Field(
        default=10.0, gt=0, le=LOCAL_EXTENT_M, description="Bounding-box width (major extent) [m]"
    )
    aspect: float = Field(default=1.0, gt=0, le=10, description="Height over width of the bounding box [1]")
    phase: float = Field(
        default=0.0, ge=-1e6, le=1e6, description="Shift along the path, as a fraction of its length [1]"
    )
    heading_mode: HeadingMode = "fixed"
    heading_rad: float = Field(
        default=1.5707963267948966,
        ge=-MAX_ANGLE_RAD,
        le=MAX_ANGLE_RAD,
        description="Heading when fixed [rad; ENU]",
    )
    curves: dict[Literal["x_m", "y_m", "rotation_rad", "scale_m", "aspect", "phase"], Curve] = Field(
        default_factory=dict
    )
    modulators: list[MotionModulator] = Field(default_factory=list, max_length=8)


# ---- Transition -----------------------------------------------------------------------------------------
class Pin(WowModel):
    """Force the vessel at start slot `from_slot` to go to end slot `to_slot`."""

    from_slot: int = Field(ge=0, lt=MAX_FLEET, description="Slot index in the start formation [1]")
    to_slot: int = Field(ge=0, lt=MAX_FLEET, description="Slot index in the end formation [1]")


class TransitionParams(WowModel):
    mode: Literal["lsap", "manual", "scp"] = "lsap"
    profile: Literal["linear", "smoothstep", "min-jerk", "trapezoid"] = "min-jerk"
    smoothness: float = Field(default=0.5, ge=0, le=1, description="0 = abrupt, 1 = gentlest [1]")
    stagger_s: float = Field(
        default=0.0, ge=0, le=MAX_SHOW_S, description="Delay between successive vessels' starts [s]"
    )
    pins: list[Pin] = Field(default_factory=list, max_length=5000)


# ---- Light ----------------------------------------------------------------------------------------------
class SolidEffect(WowModel):
    kind: Literal["solid"] = "solid"
    color: Color = "#ffffff"


class FadeEffect(WowModel):
    kind: Literal["fade"] = "fade"
    from_color: Color = "#000000"
    to_color: Color = "#ffffff"


class GradientEffect(WowModel):
    kind: Literal["gradient"] = "gradient"
    colors: list[Color] = Field(default_factory=lambda: ["#0000ff", "#ff00ff"], min_length=2, max_length=16)
    by: Literal["index", "path", "x", "y"] = "index"


class RainbowEffect(WowModel):
    kind: Literal["rainbow"] = "rainbow"
    speed_hz: float = Field(default=0.25, ge=-25, le=25, description="Hue cycles per second [Hz]")
    direction: Literal["forward", "reverse"] = "forward"
    spread: float = Field(default=1.0, ge=0, le=1000, description="Hue cycles across the fleet [1]")


class StrobeEffect(WowModel):
    kind: Literal["strobe"] = "strobe"
    color: Color = "#ffffff"
    rate_hz: float = Field(default=8.0, gt=0, le=25, description="Flash rate [Hz]")
    duty: float = Field(default=0.3, gt=0, lt=1, description="On fraction of each period [1]")


class PulseEffect(WowModel):
    kind: Literal["pulse"] = "pulse"
    color: Color = "#ffffff"
    rate_hz: float = Field(default=1.0, gt=0, le=25, description="Pulse rate [Hz]")
    floor: float = Field(default=0.1, ge=0, le=1, description="Minimum intensity [1; 0–1]")


class SparkleEffect(WowModel):
    kind: Literal["sparkle"] = "sparkle"
    color: Color = "#ffffff"
    density: float = Field(default=0.2, gt=0, le=1, description="Fraction of vessels lit at once [1]")
    rate_hz: float = Field(default=6.0, gt=0, le=25, description="Re-draw rate [Hz]")
    seed: int = Field(
        default=0, ge=0, le=MAX_SEED, description="Random seed, so the sparkle is reproducible [1]"
    )


LightEffect = Annotated[
    SolidEffect | FadeEffect | GradientEffect | RainbowEffect | StrobeEffect | PulseEffect | SparkleEffect,
    Field(discriminator="kind"),
]


class LightParams(WowModel):
    zones: list[ZoneName] = Field(default_factory=lambda: list(ALL_ZONES), min_length=1, max_length=3)
    effect: LightEffect = Field(default_factory=SolidEffect)
    intensity: float = Field(default=1.0, ge=0, le=1, description="Base intensity [1; 0–1]")
    curves: dict[Literal["intensity", "speed_hz", "rate_hz", "spread", "density"], Curve] = Field(
        default_factory=dict
    )


# ---- Jet ------------------------------------------------------------------------------------------------
class JetParams(WowModel):
    mode: Literal["on", "off", "pulse"] = "on"
    height_m: float = Field(default=3.0, ge=0, le=6, description="Nozzle height [m]")
    pulse_rate_hz: float = Field(default=0.5, gt=0, le=5, description="Pulse rate [Hz]")
    pulse_duty: float = Field(default=0.5, gt=0, lt=1, description="On fraction of each pulse [1]")
    curves: dict[Literal["height_m", "pulse_rate_hz"], Curve] = Field(default_factory=dict)


# ---- Intensity ------------------------------------------------------------------------------------------
class GainStage(WowModel):
    kind: Literal["gain"] = "gain"
    gain: float = Field(default=1.0, ge=-MAX_PARAM_VALUE, le=MAX_PARAM_VALUE, description="Multiplier [1]")
    offset: float = Field(
        default=0.0, ge=-MAX_PARAM_VALUE, le=MAX_PARAM_VALUE, description="Added after the gain [1]"
    )


class ClampStage(WowModel):
    kind: Literal["clamp"] = "clamp"
    min: float = Field(default=0.0, ge=-MAX_PARAM_VALUE, le=MAX_PARAM_VALUE, description="Lower bound [1]")
    max: float = Field(default=1.0, ge=-MAX_PARAM_VALUE, le=MAX_PARAM_VALUE, description="Upper bound [1]")


class GammaStage(WowModel):
    kind: Literal["gamma"] = "gamma"
    gamma: float = Field(default=2.2, gt=0, le=10, description="Exponent [1]")


class CurveStage(WowModel):
    kind: Literal["curve"] = "curve"
    points: list[tuple[Param, Param]] = Field(
        min_length=2, max_length=64, description="Transfer curve (input, output) pairs [1]"
    )


class SmoothStage(WowModel):
    kind: Literal["smooth"] = "smooth"
    attack_s: float = Field(default=0.01, ge=0, le=MAX_TIME_CONSTANT_S, description="Rise time constant [s]")
    release_s: float = Field(default=0.3, ge=0, le=MAX_TIME_CONSTANT_S, description="Fall time constant [s]")


class GateStage(WowModel):
    kind: Literal["gate"] = "gate"
    threshold: float = Field(default=0.5, ge=0, le=1, description="Below this the output is 0 [1]")
    hard: bool = Field(default=False, description="Output 1 above the threshold instead of passing through")


class InvertStage(WowModel):
    kind: Literal["invert"] = "invert"


ModStage = Annotated[
    GainStage | ClampStage | GammaStage | CurveStage | SmoothStage | GateStage | InvertStage,
    Field(discriminator="kind"),
]


class JumpingPattern(WowModel):
    kind: Literal["jumping"] = "jumping"
    order: Literal["sequential", "random"] = "sequential"
    group_size: int = Field(default=1, ge=1, le=MAX_FLEET, description="Vessels activated per trigger [1]")
    decay_s: float = Field(
        default=0.4, gt=0, le=MAX_TIME_CONSTANT_S, description="Exponential decay time constant [s]"
    )
    seed: int = Field(default=0, ge=0, le=MAX_SEED, description="Random seed for random order [1]")


class FlashPattern(WowModel):
    kind: Literal["flash"] = "flash"
    dim_depth: float = Field(
        default=0.7, ge=0, le=1, description="How far intensity drops before a trigger [1]"
    )
    lead_s: float = Field(
        default=0.25,
        gt=0,
        le=MAX_TIME_CONSTANT_S,
        description="Dimming starts this long before a trigger [s]",
    )


class EnvelopePattern(WowModel):
    """The chain's output is the envelope itself (no spatial pattern)."""

    kind: Literal["envelope"] = "envelope"


TriggerPattern = Annotated[JumpingPattern | FlashPattern | EnvelopePattern, Field(discriminator="kind")]


class IntensityParams(WowModel):
    target: Literal["light", "jet", "both"] = "light"
    zones: list[ZoneName] = Field(default_factory=lambda: list(ALL_ZONES), min_length=1, max_length=3)
    source: AudioSource = Field(default_factory=FeatureSource)
    pattern: TriggerPattern = Field(default_factory=EnvelopePattern)
    chain: list[ModStage] = Field(default_factory=list, max_length=16)
