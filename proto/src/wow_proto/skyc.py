"""Skybrush's compiled show format (.skyc), as far as a water show writes and reads it.

A .skyc file is a ZIP holding ``show.json`` (version 1) and any assets it points to with JSON references
(``{"$ref": "media/music.mp3"}``, resolved inside the ZIP). These models follow the published loader and
validator (skybrush-io/skybrush.js, ``packages/show-format``): a version-1 show with 1–5000 drones, each
with a version-1 trajectory of at least one point; points ``[t, [x, y, z], [control points]]`` joined by
line, quadratic or cubic Bézier segments evaluated at the time fraction of the segment; a light program
as base64 bytecode with durations in 20 ms frames; yaw setpoints ``[t, degrees]``, linear between them.

Frames: the show's axes are X forward, Y left, Z up (Skybrush's NWU), turned by ``environment.location.
orientation`` degrees from North. A water show exports with orientation 90, so X = East and Y = North: our
local ENU exactly, and yaw (a rotation about +Z) is our heading in degrees, counter-clockwise from East.

These are a third party's format, not our wire contract: unknown fields are ignored on reading (a Skybrush
file carries cameras, cues, pyro programs we do not use), and the registry does not list them.
"""

from __future__ import annotations

import base64
import itertools
import math
from typing import Annotated, Any, Literal

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, ConfigDict, Field, model_serializer, model_validator
from pydantic.alias_generators import to_camel

from wow_proto.lights import colour_runs

SKYC_VERSION = 1
MAX_DRONES = 5000
"""The loader's limit on drones in one show [1]."""
FRAME_S = 0.02
"""A light program's time unit: one frame at 50 fps [s]."""
SHOW_JSON = "show.json"

Vec3 = tuple[float, float, float]
F64 = npt.NDArray[np.float64]


class SkycError(ValueError):
    """A .skyc file (or light program) that breaks the format, with the reason."""


class SkycModel(BaseModel):
    model_config = ConfigDict(
        alias_generator=to_camel, populate_by_name=True, extra="ignore", frozen=True, allow_inf_nan=False
    )

    def dump(self) -> dict[str, Any]:
        """The JSON object as the format spells it (camelCase, no empty optionals)."""
        return self.model_dump(mode="json", by_alias=True, exclude_none=True)


def _number(c: object) -> bool:
    return isinstance(c, int | float) and not isinstance(c, bool) and math.isfinite(c)


def _finite(v: Vec3 | list[float], what: str) -> Vec3:
    if not isinstance(v, list | tuple) or len(v) != 3 or not all(_number(c) for c in v):
        raise SkycError(f"{what} must be three finite numbers, got {v!r}")
    return (float(v[0]), float(v[1]), float(v[2]))


class TrajectoryPoint(SkycModel):
    """One keypoint: the segment that ends here reaches ``point`` at ``t_s`` through ``controls``."""

    t_s: float = Field(description="Time of the keypoint [s; from the trajectory's takeoff time]")
    point: Vec3 = Field(description="Position [m; show frame X, Y, Z]")
    controls: list[Vec3] = Field(default_factory=list, max_length=2, description="Bézier controls [m]")

    @model_validator(mode="before")
    @classmethod
    def _from_list(cls, raw: Any) -> Any:
        if isinstance(raw, dict):
            return raw
        if not isinstance(raw, list | tuple) or len(raw) not in (2, 3):
            raise SkycError(f"a trajectory point is [t, [x, y, z], [controls]], got {raw!r}")
        t = raw[0]
        if not isinstance(t, int | float) or not math.isfinite(t):
            raise SkycError(f"a trajectory point's time must be a finite number, got {t!r}")
        controls = raw[2] if len(raw) == 3 else []
        if not isinstance(controls, list) or len(controls) > 2:
            raise SkycError("only line, quadratic and cubic Bézier segments are supported")
        return {
            "t_s": float(t),
            "point": _finite(raw[1], "a trajectory point"),
            "controls": [_finite(c, "a control point") for c in controls],
        }

    @model_serializer
    def _as_list(self) -> list[Any]:
        return [self.t_s, list(self.point), [list(c) for c in self.controls]]


class Trajectory(SkycModel):
    version: Literal[1] = 1
    points: list[TrajectoryPoint] = Field(min_length=1)
    takeoff_time: float | None = Field(default=None, description="Added to every point's time [s]")
    landing_time: float | None = Field(default=None, description="When the drone lands [s]")

    @model_validator(mode="after")
    def _ordered(self) -> Trajectory:
        times = [p.t_s for p in self.points]
        if any(b < a for a, b in itertools.pairwise(times)):
            raise SkycError("trajectory times go backwards")
        return self

    def times_s(self) -> F64:
        """Keypoint times on the show clock [s]."""
        return np.array([p.t_s for p in self.points]) + (self.takeoff_time or 0.0)

    def positions_at(self, times_s: npt.ArrayLike) -> F64:
        """Positions at show times, as Skybrush's player evaluates them (held before the first and after
        the last keypoint) [m; show frame], shape (n, 3)."""
        t = np.atleast_1d(np.asarray(times_s, dtype=np.float64))
        keys = self.times_s()
        out = np.empty((len(t), 3))
        seg = np.clip(np.searchsorted(keys, t, side="right"), 1, max(len(keys) - 1, 1))
        for k in np.unique(seg):
            mask = seg == k
            out[mask] = self._segment_at(int(k), t[mask], keys)
        first, last = np.array(self.points[0].point), np.array(self.points[-1].point)
        out[t <= keys[0]] = first
        out[t >= keys[-1]] = last
        return out

    def _segment_at(self, k: int, t: F64, keys: F64) -> F64:
        if len(self.points) == 1:
            return np.broadcast_to(np.array(self.points[0].point), (len(t), 3)).copy()
        a, b = self.points[k - 1], self.points[k]
        span = keys[k] - keys[k - 1]
        u = np.clip((t - keys[k - 1]) / span, 0.0, 1.0) if span > 0 else np.ones_like(t)
        return bezier(np.array([a.point, *b.controls, b.point]), u)


def bezier(control: F64, u: F64) -> F64:
    """Points of the Bézier curve through ``control`` (2–4 rows) at parameters u ∈ [0, 1], (n, 3)."""
    n = len(control) - 1
    u = u[:, None]
    coeffs = [math.comb(n, i) * (1 - u) ** (n - i) * u**i for i in range(n + 1)]
    return np.asarray(sum(c * control[i] for i, c in enumerate(coeffs)), dtype=np.float64)


class LightProgram(SkycModel):
    version: Literal[1] = 1
    data: str = Field(description="Base64 light bytecode")

    def bytecode(self) -> bytes:
        try:
            return base64.b64decode(self.data, validate=True)
        except ValueError as exc:
            raise SkycError(f"light program is not base64: {exc}") from exc


class YawControl(SkycModel):
    version: Literal[1] = 1
    setpoints: list[tuple[float, float]] = Field(description="[t [s], yaw [deg]] pairs, linear between")
    auto_yaw: bool | None = None


class DroneSettings(SkycModel):
    name: str | None = None
    home: Vec3 | None = Field(default=None, description="Where it starts [m; show frame]")
    trajectory: Trajectory
    lights: LightProgram | None = None
    yaw_control: YawControl | None = None


class Drone(SkycModel):
    type: str = "generic"
    settings: DroneSettings


class Swarm(SkycModel):
    drones: list[Drone] = Field(min_length=1, max_length=MAX_DRONES)


class Location(SkycModel):
    origin: list[float] = Field(min_length=2, max_length=3, description="[lat, lon[, alt]] [deg, deg, m]")
    orientation: float = Field(description="X axis from North, clockwise [deg]")


class Environment(SkycModel):
    type: Literal["outdoor", "indoor"] = "outdoor"
    location: Location | None = None


class AssetRef(SkycModel):
    ref: str = Field(alias="$ref", min_length=1, max_length=512)


class Audio(SkycModel):
    data: AssetRef
    filename: str | None = None
    media_type: Literal["audio/mpeg"] = "audio/mpeg"
    start_time: float = Field(default=0.0, description="When the music starts [s; show time]")


class Media(SkycModel):
    audio: Audio | None = None


class Meta(SkycModel):
    title: str | None = None
    id: str | None = None
    sources: list[str] | None = None


class ValidationSettings(SkycModel):
    max_altitude: float | None = Field(default=None, description="[m]")
    max_velocity_xy: float | None = Field(default=None, alias="maxVelocityXY", description="[m/s]")
    max_velocity_z: float | None = Field(default=None, alias="maxVelocityZ", description="[m/s]")
    min_distance: float | None = Field(default=None, description="[m]")


class Settings(SkycModel):
    validation: ValidationSettings | None = None


class SkycShow(SkycModel):
    """``show.json`` of a .skyc file."""

    version: Annotated[int, Field(description="Show specification version [1]")] = SKYC_VERSION
    environment: Environment = Field(default_factory=Environment)
    swarm: Swarm
    media: Media | None = None
    meta: Meta | None = None
    settings: Settings | None = None

    @model_validator(mode="after")
    def _version(self) -> SkycShow:
        if self.version != SKYC_VERSION:
            raise SkycError(f"only version {SKYC_VERSION} .skyc shows are supported (got {self.version})")
        return self


# ---- light programs -------------------------------------------------------------------------------------
END, NOP, SLEEP, WAIT_UNTIL, SET_COLOR, SET_GRAY, SET_BLACK, SET_WHITE = 0, 1, 2, 3, 4, 5, 6, 7
FADE_TO_COLOR, FADE_TO_GRAY, FADE_TO_BLACK, FADE_TO_WHITE, LOOP_BEGIN, LOOP_END = 8, 9, 10, 11, 12, 13
SET_PYRO, SET_PYRO_ALL = 20, 21
MAX_FRAMES_RUN = 2**28
"""Longest single instruction we write [frames]; longer holds are split."""


def _varuint(n: int) -> bytes:
    out = bytearray()
    while True:
        byte = n & 0x7F
        n >>= 7
        out.append(byte | (0x80 if n else 0))
        if not n:
            return bytes(out)


def encode_lights(times_s: F64, rgb: npt.NDArray[np.uint8]) -> bytes:
    """Bytecode for a sample-and-hold colour track: colour ``rgb[k]`` from ``times_s[k]`` until the next
    sample (the last held for one sample period). Runs of one colour become one SET_COLOR; boundaries are
    rounded to whole frames from the start, so rounding never accumulates."""
    if len(times_s) == 0:
        return bytes([END])
    period = float(times_s[1] - times_s[0]) if len(times_s) > 1 else FRAME_S
    starts, ends = colour_runs(rgb)
    out = bytearray()
    if times_s[0] > 0:
        out += bytes([SLEEP]) + _varuint(round(float(times_s[0]) / FRAME_S))
    for a, b in zip(starts, ends, strict=True):
        t_end = float(times_s[b]) if b < len(times_s) else float(times_s[-1]) + period
        frames = round(t_end / FRAME_S) - round(float(times_s[a]) / FRAME_S)
        r, g, bl = (int(c) for c in rgb[a])
        while frames > 0:
            step = min(frames, MAX_FRAMES_RUN)
            out += bytes([SET_COLOR, r, g, bl]) + _varuint(step)
            frames -= step
    out.append(END)
    return bytes(out)


class _Reader:
    def __init__(self, data: bytes) -> None:
        self.data, self.i = data, 0

    def byte(self) -> int:
        if self.i >= len(self.data):
            raise SkycError("light program ends in the middle of an instruction")
        b = self.data[self.i]
        self.i += 1
        return b

    def varuint(self) -> int:
        value, shift = 0, 0
        while True:
            b = self.byte()
            value |= (b & 0x7F) << shift
            shift += 7
            if b < 0x80:
                return value
            if shift > 63:
                raise SkycError("light program has an overlong number")


Segment = tuple[float, float, tuple[float, float, float], tuple[float, float, float]]
"""(start [s], end [s], colour at start, colour at end), colours 0–255."""

MAX_SEGMENTS = 2_000_000
"""A light program unrolls into at most this many segments (loops can be infinite)."""


_SET_OR_FADE = {SET_COLOR: False, FADE_TO_COLOR: True, SET_GRAY: False, FADE_TO_GRAY: True}
_FIXED_GRAY = {SET_BLACK: (0.0, False), SET_WHITE: (255.0, False), FADE_TO_BLACK: (0.0, True),
               FADE_TO_WHITE: (255.0, True)}  # fmt: skip


class _Player:
    """Runs a light program the way Skybrush's player does, collecting the segments it plays."""

    def __init__(self, data: bytes) -> None:
        self.rd = _Reader(data)
        self.loops: list[list[int]] = []
        self.segs: list[Segment] = []
        self.t = 0.0
        self.color = (0.0, 0.0, 0.0)

    def play(self) -> list[Segment]:
        while self.rd.i < len(self.rd.data):
            if len(self.segs) > MAX_SEGMENTS:
                raise SkycError("light program plays too many segments (an endless loop?)")
            op = self.rd.byte()
            if op == END:
                break
            self._step(op)
        return [s for s in self.segs if s[1] > s[0]]

    def _step(self, op: int) -> None:
        rd = self.rd
        if op == NOP:
            return
        if op == SLEEP:
            self._go(self.color, rd.varuint(), fade=False)
        elif op == WAIT_UNTIL:
            frames = round((rd.varuint() * FRAME_S - self.t) / FRAME_S)
            self._go(self.color, max(frames, 0), fade=False)
        elif op in _SET_OR_FADE:
            rgb = op in (SET_COLOR, FADE_TO_COLOR)
            c = (float(rd.byte()), float(rd.byte()), float(rd.byte())) if rgb else (float(rd.byte()),) * 3
            self._go(c, rd.varuint(), fade=_SET_OR_FADE[op])
        elif op in _FIXED_GRAY:
            gray, fade = _FIXED_GRAY[op]
            self._go((gray, gray, gray), rd.varuint(), fade=fade)
        elif op in (LOOP_BEGIN, LOOP_END):
            self._loop(op)
        elif op in (SET_PYRO, SET_PYRO_ALL):
            rd.byte()  # the pyro channel: nothing a boat fires
        else:
            raise SkycError(f"unknown light program instruction {op}")

    def _go(self, c: tuple[float, float, float], frames: int, *, fade: bool) -> None:
        end = self.t + frames * FRAME_S
        self.segs.append((self.t, end, self.color if fade else c, c))
        self.t, self.color = end, c

    def _loop(self, op: int) -> None:
        if op == LOOP_BEGIN:
            n = self.rd.byte()
            self.loops.append([self.rd.i, n if n > 0 else -1])  # 0: for ever
            return
        if not self.loops:
            raise SkycError("light program ends a loop it never began")
        self.loops[-1][1] -= 1
        if self.loops[-1][1] != 0:
            self.rd.i = self.loops[-1][0]
        else:
            self.loops.pop()


def decode_lights(data: bytes) -> list[Segment]:
    """The colour segments a light program plays, as Skybrush's player plays them."""
    return _Player(data).play()


def colors_at(segments: list[Segment], times_s: npt.ArrayLike) -> F64:
    """The colour a light program shows at each time [0–255], shape (n, 3); black before it starts and
    the last colour after it ends."""
    t = np.atleast_1d(np.asarray(times_s, dtype=np.float64))
    out = np.zeros((len(t), 3))
    if not segments:
        return out
    starts = np.array([s[0] for s in segments])
    k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(segments) - 1)
    for j in np.unique(k):
        a, b, c0, c1 = segments[int(j)]
        mask = k == j
        frac = np.clip((t[mask] - a) / (b - a), 0.0, 1.0)[:, None]
        out[mask] = np.array(c0) + (np.array(c1) - np.array(c0)) * frac  # exact on a hold
    out[t < segments[0][0]] = 0.0
    return out


# ---- the loader's rules, on the raw file --------------------------------------------------------------
def loader_problems(raw_zip: bytes) -> list[str]:
    """What Skybrush's loader would refuse in a .skyc file, checked on the raw JSON (not through the models
    above): a ZIP with show.json; version 1; 1–5000 drones, each an object with settings and a version-1
    trajectory whose points are a non-empty list and whose takeoff and landing times are numbers if given;
    an outdoor or indoor environment with a list of cameras; every ``$ref`` found in the ZIP; light
    programs of version 1 that decode; yaw controls of version 1 with a list of setpoints. Empty: loadable."""
    import json

    from wow_proto.zips import open_zip, read_member

    try:
        with open_zip(raw_zip) as z:
            names = set(z.namelist())
            spec = json.loads(read_member(z, SHOW_JSON))
    except (KeyError, ValueError) as exc:  # ZipReadError and json's errors are ValueErrors
        return [f"not a .skyc file: {exc}"]
    except RecursionError:  # json nests no deeper than the interpreter's stack; a show needs five levels
        return ["not a .skyc file: show.json nests too deeply"]
    if not isinstance(spec, dict):
        return ["show.json is not an object"]
    problems = [] if spec.get("version") == 1 else ["only version 1 files are supported"]
    problems += _drone_problems(spec)
    problems += _environment_problems(spec.get("environment"))
    problems += [f"reference to {r} not in the file" for r in _refs(spec) if r not in names]
    return problems


def _drone_problems(spec: dict[str, Any]) -> list[str]:
    drones = (spec.get("swarm") or {}).get("drones") if isinstance(spec.get("swarm"), dict) else None
    if not isinstance(drones, list) or not drones:
        return ["show specification contains no drones"]
    if len(drones) > MAX_DRONES:
        return [f"too many drones; the maximum is {MAX_DRONES}"]
    out: list[str] = []
    for k, d in enumerate(drones):
        settings = d.get("settings") if isinstance(d, dict) else None
        traj = settings.get("trajectory") if isinstance(settings, dict) else None
        if traj is None:
            out.append(f"drone {k}: no trajectory")
            continue
        if not isinstance(traj, dict) or traj.get("version") != 1:
            out.append(f"drone {k}: only version 1 trajectories are supported")
        elif not isinstance(traj.get("points"), list) or not traj["points"]:
            out.append(f"drone {k}: trajectory schema mismatch (no points)")
        elif any(not isinstance(traj.get(f, 0), int | float) for f in ("takeoffTime", "landingTime")):
            out.append(f"drone {k}: trajectory schema mismatch (takeoff or landing time)")
        out += [f"drone {k}: {p}" for p in _payload_problems(settings)]  # type: ignore[arg-type]
    return out


def _payload_problems(settings: dict[str, Any]) -> list[str]:
    out: list[str] = []
    lights = settings.get("lights")
    if lights is not None:
        if not isinstance(lights, dict) or lights.get("version") != 1:
            out.append("only version 1 light programs are supported")
        else:
            try:
                decode_lights(base64.b64decode(str(lights.get("data", "")), validate=True))
            except (SkycError, ValueError) as exc:
                out.append(f"light program: {exc}")
    yaw = settings.get("yawControl")
    if yaw is not None and (
        not isinstance(yaw, dict) or yaw.get("version") != 1 or not isinstance(yaw.get("setpoints"), list)
    ):
        out.append("yaw control schema mismatch")
    return out


def _environment_problems(env: Any) -> list[str]:
    if env is None:
        return []
    if not isinstance(env, dict):
        return ["invalid environment"]
    out = [] if env.get("type", "outdoor") in ("outdoor", "indoor") else ["invalid environment type"]
    if not isinstance(env.get("cameras", []), list):
        out.append("environment cameras must be a list")
    return out


def _refs(node: Any) -> list[str]:
    if isinstance(node, dict):
        own = [node["$ref"]] if isinstance(node.get("$ref"), str) else []
        return own + [r for v in node.values() for r in _refs(v)]
    if isinstance(node, list):
        return [r for v in node for r in _refs(v)]
    return []
