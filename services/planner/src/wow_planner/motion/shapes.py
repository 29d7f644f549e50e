"""Formation primitives as parametric vector paths, normalised to their bounding box.

Every shape becomes a ``ShapePath``: a polyline centred on its bounding box with the larger extent equal to 1.
Vessels are then spread along it by arc length. A grid is a lattice of points rather than a curve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from wow_proto.clips import (
    ArcShape,
    CircleShape,
    EllipseShape,
    FigureEightShape,
    GridShape,
    HeartShape,
    LineShape,
    PolygonShape,
    Shape,
    SpiralShape,
    StarShape,
    SvgShape,
)

F64 = npt.NDArray[np.float64]
_DENSE = 1024


class ShapeError(ValueError):
    """A shape cannot be built (for example an SVG path with no length)."""


@dataclass(frozen=True)
class ShapePath:
    points: F64
    """Polyline vertices [1; normalised bbox units], shape (M, 2)."""
    closed: bool
    lattice: bool = False
    """True for point sets (grids): vessels take the points in order instead of spreading by arc length."""

    @property
    def cumulative(self) -> F64:
        pts = self._loop()
        seg = np.hypot(*np.diff(pts, axis=0).T)
        return np.concatenate([[0.0], np.cumsum(seg)])

    def _loop(self) -> F64:
        return np.vstack([self.points, self.points[:1]]) if self.closed else self.points


def _normalise(points: F64, closed: bool, lattice: bool = False) -> ShapePath:
    lo, hi = points.min(axis=0), points.max(axis=0)
    extent = float(np.max(hi - lo))
    if extent <= 0:
        raise ShapeError("shape has no extent")
    centred = (points - (lo + hi) / 2) / extent
    return ShapePath(_common_origin(centred) if closed else centred, closed, lattice)


def _common_origin(points: F64) -> F64:
    """Run a closed path counter-clockwise from where it crosses the +x axis.

    Every closed shape then numbers its slots from the same place and in the same sense, so swapping one
    shape for another leaves each vessel near where it was.
    """
    x, y = points[:, 0], points[:, 1]
    area = float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    pts = points if area >= 0 else points[::-1]
    nxt = np.roll(pts, -1, axis=0)
    crossing = np.flatnonzero((pts[:, 1] < 0) & (nxt[:, 1] >= 0) & ((pts[:, 0] + nxt[:, 0]) > 0))
    if len(crossing) == 0:
        return pts
    i = int(crossing[np.argmax(pts[crossing, 0])])
    a, b = pts[i], nxt[i]
    u = -a[1] / (b[1] - a[1]) if b[1] != a[1] else 0.0
    start = a + u * (b - a)
    rolled = np.roll(pts, -(i + 1), axis=0)
    if np.hypot(*(rolled[0] - start)) < 1e-12:
        return rolled
    return np.vstack([start, rolled])


def _angles(n: int, closed: bool = True) -> F64:
    return np.linspace(0.0, 2 * np.pi, n, endpoint=not closed)


def _circle() -> F64:
    a = _angles(_DENSE)
    return np.column_stack([np.cos(a), np.sin(a)])


def _ellipse(s: EllipseShape) -> F64:
    a = _angles(_DENSE)
    return np.column_stack([np.cos(a), s.minor_ratio * np.sin(a)])


def _arc(s: ArcShape) -> F64:
    a = np.linspace(-s.sweep_rad / 2, s.sweep_rad / 2, _DENSE) + np.pi / 2
    return np.column_stack([np.cos(a), np.sin(a)])


def _polygon(s: PolygonShape) -> F64:
    a = _angles(s.sides) + np.pi / 2
    return np.column_stack([np.cos(a), np.sin(a)])


def _star(s: StarShape) -> F64:
    a = _angles(2 * s.points) + np.pi / 2
    r = np.where(np.arange(2 * s.points) % 2 == 0, 1.0, s.inner_ratio)
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def _spiral(s: SpiralShape) -> F64:
    u = np.linspace(0.0, 1.0, _DENSE * max(1, int(np.ceil(s.turns))))
    r = s.inner_ratio + (1 - s.inner_ratio) * u
    a = 2 * np.pi * s.turns * u
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def _heart() -> F64:
    t = _angles(_DENSE)
    x = 16 * np.sin(t) ** 3
    y = 13 * np.cos(t) - 5 * np.cos(2 * t) - 2 * np.cos(3 * t) - np.cos(4 * t)
    return np.column_stack([x, y])


def _figure_eight() -> F64:
    t = _angles(_DENSE)
    return np.column_stack([np.sin(t), np.sin(t) * np.cos(t)])


def grid_points(rows: int, cols: int, n: int) -> F64:
    """Lattice points in serpentine order (so neighbours in slot order are neighbours in space)."""
    rows = max(rows, int(np.ceil(n / cols)))
    pts: list[tuple[float, float]] = []
    for r in range(rows):
        cs = range(cols) if r % 2 == 0 else range(cols - 1, -1, -1)
        pts.extend((float(c), float(-r)) for c in cs)
    return np.asarray(pts[:n], dtype=np.float64) if n > 1 else np.zeros((1, 2))


def _svg(s: SvgShape) -> tuple[F64, bool]:
    from svgelements import Path  # imported lazily: only SVG clips need it

    try:
        path = Path(s.path_d)
        length = float(path.length())
    except Exception as exc:  # svgelements raises assorted errors on bad input
        raise ShapeError(f"cannot parse SVG path: {exc}") from exc
    if not np.isfinite(length) or length <= 0:
        raise ShapeError("SVG path has no length")
    ts = np.linspace(0.0, 1.0, _DENSE * 2)
    pts = np.asarray(path.npoint(ts), dtype=np.float64)
    pts[:, 1] *= -1  # SVG's y axis points down; ENU north points up
    closed = bool(np.hypot(*(pts[0] - pts[-1])) < 1e-6 * max(length, 1.0))
    return (pts[:-1] if closed else pts), closed


def build_path(shape: Shape, n_vessels: int = 0) -> ShapePath:  # noqa: PLR0911 - one return per shape
    """The normalised path of a shape; grids need the vessel count to lay out their lattice."""
    match shape:
        case CircleShape():
            return _normalise(_circle(), True)
        case EllipseShape():
            return _normalise(_ellipse(shape), True)
        case LineShape():
            return _normalise(np.array([[-0.5, 0.0], [0.5, 0.0]]), False)
        case ArcShape():
            return _normalise(_arc(shape), False)
        case PolygonShape():
            return _normalise(_polygon(shape), True)
        case StarShape():
            return _normalise(_star(shape), True)
        case SpiralShape():
            return _normalise(_spiral(shape), False)
        case HeartShape():
            return _normalise(_heart(), True)
        case FigureEightShape():
            return _normalise(_figure_eight(), True)
        case GridShape():
            return _normalise(grid_points(shape.rows, shape.cols, max(n_vessels, 2)), False, lattice=True)
        case SvgShape():
            pts, closed = _svg(shape)
            return _normalise(pts, closed)
    raise ShapeError(f"unknown shape {shape!r}")
