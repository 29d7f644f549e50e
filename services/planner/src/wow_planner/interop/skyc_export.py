"""A compiled show as a Skybrush .skyc file: Bézier trajectories, light programs, yaw, home, the music.

Between two stored samples a vessel flies the cubic Hermite curve through their positions and tangents, and
a cubic Hermite segment *is* a cubic Bézier (controls a third of the tangent in from each end), so the
exported curve can be exact. Runs of samples are then merged into one Bézier (controls along the end
tangents, scaled to the longer span) as long as it stays within ``tolerance_m`` of our curve at every knot
and half-knot; the result is checked against our curve at 100 Hz and the largest error is reported, never
assumed. The boats sit on the water, so z = 0.

The fit is made at 0.8 of the tolerance (tighter if the 100 Hz check fails), since between its check
points a merged curve can stray a little further.

A drone has one light; a boat has three rings. ``zone`` picks the ring that is exported (the waterline
ring by default: it is the one seen from the shore), or ``brightest`` takes, sample by sample, the ring
with the most light. Colours carry the intensity (r, g, b scaled by i).
"""

from __future__ import annotations

import base64
import io
import json
import zipfile
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt
from wow_proto.lights import lit_rgb
from wow_proto.show import LIGHT_ZONES
from wow_proto.show_sampler import Show
from wow_proto.skyc import (
    SHOW_JSON,
    AssetRef,
    Audio,
    Drone,
    DroneSettings,
    Environment,
    LightProgram,
    Location,
    Media,
    Meta,
    Settings,
    SkycShow,
    Swarm,
    Trajectory,
    TrajectoryPoint,
    ValidationSettings,
    YawControl,
    bezier,
    encode_lights,
)

F64 = npt.NDArray[np.float64]
ZoneChoice = Literal["internal", "waterline", "submersible", "brightest"]
TOLERANCE_M = 0.01
"""How far the exported curve may stray from ours [m]."""
YAW_TOLERANCE_DEG = 0.5
"""How far the exported yaw may stray from our heading [deg]."""
MAX_SPAN = 600
"""Most samples one Bézier may span (60 s at 10 Hz), to keep each fit check short [1]."""
CHECK_HZ = 100.0
"""Rate at which the export is checked against our curve [Hz]."""
AUDIO_ASSET = "media/music.mp3"


class SkycExportError(ValueError):
    """A show that cannot be written as .skyc, with the reason."""


@dataclass(frozen=True)
class SkycExport:
    raw: bytes
    """The .skyc file (a ZIP)."""
    show: SkycShow
    max_error_m: float
    """Largest distance between the exported curve and ours, sampled at 100 Hz [m]."""
    max_yaw_error_deg: float
    """Largest difference between exported yaw and our heading at the same samples [deg]."""
    segments: int
    """Bézier segments over the whole fleet [1]."""


# ---- trajectories --------------------------------------------------------------------------------------
def _span_fits(t: F64, p: F64, v: F64, i: int, j: int, tol: float) -> bool:
    """Whether one cubic from knot i to knot j, its controls on the end tangents, stays within tol of the
    Hermite curve at every knot and half-knot between them."""
    span = t[j] - t[i]
    ctrl = np.array([p[i], p[i] + v[i] * span / 3, p[j] - v[j] * span / 3, p[j]])
    dt = t[i + 1 : j + 1] - t[i:j]
    mids = (p[i:j] + p[i + 1 : j + 1]) / 2 + (v[i:j] - v[i + 1 : j + 1]) * dt[:, None] / 8
    at = np.concatenate([t[i + 1 : j], (t[i:j] + t[i + 1 : j + 1]) / 2])
    want = np.concatenate([p[i + 1 : j], mids])
    u = (at - t[i]) / span
    got = bezier(ctrl, u)
    return bool(np.all(np.hypot(*(got - want).T) <= tol))


def _longest_span(t: F64, p: F64, v: F64, i: int, tol: float) -> int:
    """The farthest knot j (up to MAX_SPAN on) one Bézier from knot i reaches within tol: doubling,
    then bisection (a span of one is exact, so there is always an answer)."""
    last = min(len(t) - 1, i + MAX_SPAN)
    lo, hi = i + 1, None
    while lo < last:
        j = min(i + 2 * (lo - i), last)
        if not _span_fits(t, p, v, i, j, tol):
            hi = j
            break
        lo = j
    if hi is None:
        return lo
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if _span_fits(t, p, v, i, mid, tol):
            lo = mid
        else:
            hi = mid
    return lo


def fit_trajectory(t: F64, p: F64, v: F64, tol_m: float = TOLERANCE_M) -> Trajectory:
    """Bézier keypoints for the Hermite curve through positions p (n, 2) [m] with tangents v (n, 2)
    [m/s] at times t [s], coordinates rounded to 0.01 mm."""
    points = [TrajectoryPoint(t_s=float(t[0]), point=_xyz(p[0]))]
    i = 0
    while i < len(t) - 1:
        j = _longest_span(t, p, v, i, tol_m)
        span = t[j] - t[i]
        still = bool(np.allclose(p[i], p[j]) and np.allclose(v[i], 0) and np.allclose(v[j], 0))
        controls = [] if still else [_xyz(p[i] + v[i] * span / 3), _xyz(p[j] - v[j] * span / 3)]
        points.append(TrajectoryPoint(t_s=round(float(t[j]), 6), point=_xyz(p[j]), controls=controls))
        i = j
    return Trajectory(points=points, takeoff_time=0.0)


def _xyz(p: F64) -> tuple[float, float, float]:
    return (round(float(p[0]), 5), round(float(p[1]), 5), 0.0)


def fit_yaw(t: F64, heading_rad: F64, tol_deg: float = YAW_TOLERANCE_DEG) -> YawControl:
    """Yaw setpoints [deg; CCW from the show's X axis, East], linear between them, within tol_deg of the
    heading at every sample (the heading is unwrapped, so a turn never takes the long way round)."""
    deg = np.degrees(heading_rad)
    keep = [0]
    i = 0
    while i < len(t) - 1:
        j = i + 1
        while j + 1 < len(t) and j + 1 - i <= MAX_SPAN:
            u = (t[i + 1 : j + 2] - t[i]) / (t[j + 1] - t[i])
            line = deg[i] + (deg[j + 1] - deg[i]) * u
            if np.max(np.abs(line - deg[i + 1 : j + 2])) > tol_deg:
                break
            j += 1
        keep.append(j)
        i = j
    return YawControl(setpoints=[(float(t[k]), round(float(deg[k]), 4)) for k in keep])


# ---- lights --------------------------------------------------------------------------------------------
def light_colors(lights_rgbi: npt.NDArray[np.uint8], zone: ZoneChoice) -> npt.NDArray[np.uint8]:
    """One colour per light sample [0–255], intensity applied: the chosen zone, or the brightest one."""
    rgb = lit_rgb(lights_rgbi)
    if zone == "brightest":
        k = np.argmax(rgb.sum(axis=2, dtype=np.int32), axis=1)
        chosen: npt.NDArray[np.uint8] = rgb[np.arange(len(rgb)), k]
        return chosen
    return rgb[:, LIGHT_ZONES.index(zone)]


# ---- the file ------------------------------------------------------------------------------------------
def export_skyc(
    show: Show,
    *,
    zone: ZoneChoice = "waterline",
    tolerance_m: float = TOLERANCE_M,
    title: str | None = None,
    audio_mp3: bytes | None = None,
    audio_filename: str | None = None,
    audio_start_s: float = 0.0,
) -> SkycExport:
    """The whole show as .skyc bytes, checked against our curve."""
    if not 0 < tolerance_m <= 1:
        raise SkycExportError(f"tolerance must be in (0, 1] m, got {tolerance_m}")
    h = show.header
    drones, worst, worst_yaw, segments = [], 0.0, 0.0, 0
    for vid in show.vessel_ids:
        drone, err, yaw_err = _drone(show, vid, zone, tolerance_m)
        drones.append(drone)
        worst, worst_yaw = max(worst, err), max(worst_yaw, yaw_err)
        segments += len(drone.settings.trajectory.points) - 1
    media = None
    if audio_mp3 is not None:
        media = Media(
            audio=Audio(data=AssetRef(ref=AUDIO_ASSET), filename=audio_filename, start_time=audio_start_s)
        )
    spec = SkycShow(
        environment=Environment(
            location=Location(origin=[h.origin.lat_deg, h.origin.lon_deg, h.origin.alt_m], orientation=90.0)
        ),
        swarm=Swarm(drones=drones),
        media=media,
        meta=Meta(
            title=title, id=h.show_id, sources=[f"wow-show {h.content_hash}"] if h.content_hash else None
        ),
        settings=Settings(validation=_validation(show)),
    )
    return SkycExport(_zip(spec, audio_mp3), spec, worst, worst_yaw, segments)


def _drone(show: Show, vid: str, zone: ZoneChoice, tol: float) -> tuple[Drone, float, float]:
    h = show.header
    m = show.motion_samples(vid)
    t = np.arange(len(m["x_m"])) / h.motion_rate_hz
    p = np.stack([m["x_m"], m["y_m"]], axis=1)
    v = np.stack([m["vx_mps"], m["vy_mps"]], axis=1)
    yaw = fit_yaw(t, m["heading_rad"])
    # Fitted at knots and half-knots, checked at 100 Hz: tighten the fit until the check passes.
    for fit_tol in (0.8 * tol, 0.4 * tol, 0.1 * tol):
        trajectory = fit_trajectory(t, p, v, fit_tol)
        err, yaw_err = _errors(show, vid, trajectory, yaw)
        if err <= tol:
            break
    lights = show.light_samples(vid)
    lt = np.arange(len(lights)) / h.light_rate_hz
    program = encode_lights(lt, light_colors(lights, zone))
    settings = DroneSettings(
        name=vid,
        home=_xyz(p[0]),
        trajectory=trajectory,
        lights=LightProgram(data=base64.b64encode(program).decode()),
        yaw_control=yaw,
    )
    return Drone(settings=settings), err, yaw_err


def _errors(show: Show, vid: str, trajectory: Trajectory, yaw: YawControl) -> tuple[float, float]:
    """The export against our own curve and heading, at CHECK_HZ over the whole show [m], [deg]."""
    dense = np.arange(0.0, show.header.duration_s + 1e-9, 1.0 / CHECK_HZ)
    ours = show.motion_at(vid, dense)
    got = trajectory.positions_at(dense)
    err = float(np.max(np.hypot(got[:, 0] - ours["x_m"], got[:, 1] - ours["y_m"])))
    st = np.array([s[0] for s in yaw.setpoints])
    sd = np.array([s[1] for s in yaw.setpoints])
    yaw_err = float(np.max(np.abs(np.interp(dense, st, sd) - np.degrees(ours["heading_rad"]))))
    return err, yaw_err


def _validation(show: Show) -> ValidationSettings | None:
    lim = show.header.limits
    if lim is None:
        return None
    return ValidationSettings(
        max_altitude=0.0, max_velocity_xy=lim.max_speed_mps, max_velocity_z=0.0, min_distance=lim.separation_m
    )


def _zip(spec: SkycShow, audio_mp3: bytes | None) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr(SHOW_JSON, json.dumps(spec.dump(), separators=(",", ":"), allow_nan=False))
        if audio_mp3 is not None:
            z.writestr(AUDIO_ASSET, audio_mp3, compress_type=zipfile.ZIP_STORED)
    return buf.getvalue()
