"""Place N vessels on a formation and animate it over a Motion clip.

Vessel k always takes slot k along the path (counted from the path's start), so a later change of shape keeps
every vessel's order and approximate place. Closed paths spread vessels evenly by arc length; open paths
include both endpoints. The phase shifts every vessel along the path by ``phase × loop length``; on an open
path the loop has one extra spacing past the end, so a vessel shifted past the end re-enters at the start.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline
from wow_proto.clips import MotionParams, PathsShape, VesselPath

from wow_planner.motion.curves import param_series
from wow_planner.motion.shapes import ShapeError, ShapePath, build_path

F64 = npt.NDArray[np.float64]
ANIMATABLE = ("x_m", "y_m", "rotation_rad", "scale_m", "aspect", "phase")


@dataclass(frozen=True)
class FormationSamples:
    """A formation over time."""

    t_s: F64
    """Sample times [s; clip-relative], shape (T,)."""
    pos_m: F64
    """Positions [m; local ENU], shape (N, T, 2)."""
    heading_rad: F64
    """Headings [rad; ENU], shape (N, T)."""


def loop_length(path: ShapePath, n: int) -> float:
    """Length of the loop the phase wraps around [1; path units]."""
    total = float(path.cumulative[-1])
    if path.closed or n < 2:
        return total
    return total * n / (n - 1)


def arc_positions(path: ShapePath, n: int, phase: F64) -> F64:
    """Arc-length position of each slot at each phase, shape (T, n) [1; path units]."""
    total = float(path.cumulative[-1])
    slots = np.arange(n, dtype=np.float64)
    if path.closed:
        return np.mod(slots[None, :] / n + phase[:, None], 1.0) * total
    if n < 2:
        return np.mod(phase[:, None], 1.0) * total + 0 * slots[None, :]
    x = np.mod(slots[None, :] + phase[:, None] * n, n)
    return np.minimum(x, n - 1) * total / (n - 1)


def points_at(path: ShapePath, s: F64) -> tuple[F64, F64]:
    """Points and unit tangents at arc positions s (any shape) → (..., 2), (..., 2)."""
    cum = path.cumulative
    verts = np.vstack([path.points, path.points[:1]]) if path.closed else path.points
    j = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(verts) - 2)
    seg = verts[j + 1] - verts[j]
    length = np.maximum(cum[j + 1] - cum[j], 1e-12)
    u = ((s - cum[j]) / length)[..., None]
    tangent = seg / length[..., None]
    return verts[j] + u * seg, tangent


def _lattice(path: ShapePath, n: int, phase: F64) -> tuple[F64, F64]:
    shift = np.round(phase * n).astype(int)
    idx = np.mod(np.arange(n)[None, :] + shift[:, None], n)
    pts = path.points[idx]
    return pts, np.tile(np.array([1.0, 0.0]), (*idx.shape, 1))


def _series(params: MotionParams, name: str, t: F64, modulation: Mapping[str, F64]) -> F64:
    base = param_series(float(getattr(params, name)), params.curves.get(name), t)  # type: ignore[call-overload]
    return base + modulation.get(name, 0.0)


def _normalised(path: ShapePath, n: int, phase: F64, aspect: F64) -> tuple[F64, F64]:
    """Slot points (T, n, 2) and tangents in bbox units, spread by arc length in the stretched geometry."""
    if path.lattice:
        pts, tan = _lattice(path, n, phase)
        return pts * np.stack([np.ones_like(aspect), aspect], axis=-1)[:, None, :], tan
    pts = np.empty((len(phase), n, 2))
    tan = np.empty_like(pts)
    key = np.round(aspect, 4)  # times whose aspect agrees to 1e-4 share one arc-length table
    for value in np.unique(key):
        rows = key == value
        stretched = ShapePath(path.points * np.array([1.0, float(aspect[rows][0])]), path.closed)
        p, g = points_at(stretched, arc_positions(stretched, n, phase[rows]))
        pts[rows], tan[rows] = p, g
    return pts, tan


def sample_formation(
    params: MotionParams,
    n: int,
    t_s: npt.ArrayLike,
    *,
    modulation: Mapping[str, F64] | None = None,
    path: ShapePath | None = None,
) -> FormationSamples:
    """Positions and headings of n vessels at clip-relative times t_s.

    ``modulation`` adds per-time offsets to animatable parameters (audio-reactive motion).
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
    mod = modulation or {}
    if isinstance(params.shape, PathsShape):
        return _sample_paths(params, params.shape, n, t, mod)
    path = path or build_path(params.shape, n)
    v = {name: _series(params, name, t, mod) for name in ANIMATABLE}
    pts, tan = _normalised(path, n, v["phase"], np.maximum(v["aspect"], 1e-3))
    cos, sin = np.cos(v["rotation_rad"])[:, None], np.sin(v["rotation_rad"])[:, None]
    scale = np.maximum(v["scale_m"], 1e-3)[:, None]
    centre = np.stack([v["x_m"], v["y_m"]], -1)[:, None, :]
    world = _rotated(cos, sin, pts) * scale[..., None] + centre
    heading = _headings(params, world, _rotated(cos, sin, tan), centre, t)
    return FormationSamples(t, np.transpose(world, (1, 0, 2)), heading.T)


def _sample_paths(
    params: MotionParams, shape: PathsShape, n: int, t: F64, mod: Mapping[str, F64]
) -> FormationSamples:
    """Imported paths: vessel k follows path k, moved by the clip's position and rotation."""
    if len(shape.paths) != n:
        raise ShapeError(
            f"the clip holds {len(shape.paths)} paths for a fleet of {n}: it needs one per vessel"
        )
    local = np.stack([path_positions(p, t) for p in shape.paths], axis=1)  # (T, n, 2)
    tangent = np.gradient(local, t, axis=0) if len(t) > 1 else np.zeros_like(local)
    rot = _series(params, "rotation_rad", t, mod)
    cos, sin = np.cos(rot)[:, None], np.sin(rot)[:, None]
    centre = np.stack([_series(params, "x_m", t, mod), _series(params, "y_m", t, mod)], -1)[:, None, :]
    world = _rotated(cos, sin, local) + centre
    heading = _headings(params, world, _rotated(cos, sin, tangent), world.mean(axis=1, keepdims=True), t)
    for k, p in enumerate(shape.paths):
        if p.heading_rad is not None:
            heading[:, k] = np.interp(t, p.t_s, np.unwrap(np.asarray(p.heading_rad))) + rot
    return FormationSamples(t, np.transpose(world, (1, 0, 2)), heading.T)


def path_positions(path: VesselPath, t: F64) -> F64:
    """A path's positions (T, 2) at clip times [m; the path's frame]: a cubic spline through the keys
    (continuous velocity and acceleration, so the validator's limits mean what they say), held before the
    first key and after the last."""
    keys = np.asarray(path.t_s)
    xy = np.column_stack([path.x_m, path.y_m])
    if len(keys) == 1:
        return np.repeat(xy, len(t), axis=0)
    spline = CubicSpline(keys, xy, axis=0, bc_type="natural" if len(keys) < 4 else "not-a-knot")
    return np.asarray(spline(np.clip(t, keys[0], keys[-1])), dtype=np.float64)


def _rotated(cos: F64, sin: F64, v: F64) -> F64:
    """Each time's rotation applied to its (T, n, 2) vectors; cos and sin are (T, 1)."""
    out = np.empty_like(v)
    out[..., 0] = cos * v[..., 0] - sin * v[..., 1]
    out[..., 1] = sin * v[..., 0] + cos * v[..., 1]
    return out


def _headings(params: MotionParams, world: F64, tangent: F64, centre: F64, t: F64) -> F64:
    match params.heading_mode:
        case "fixed":
            return np.full(world.shape[:2], params.heading_rad)
        case "tangent":
            return np.arctan2(tangent[..., 1], tangent[..., 0])
        case "outward":
            d = world - centre
            return np.arctan2(d[..., 1], d[..., 0])
        case "inward":
            d = centre - world
            return np.arctan2(d[..., 1], d[..., 0])
    raise ValueError(f"unknown heading mode {params.heading_mode!r}")
