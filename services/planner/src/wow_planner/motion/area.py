"""How far inside the show area a point is, fast for a whole show.

The exact signed distance to a polygon costs every point × every edge. The area does not change between edits,
so its signed distance is sampled once on a grid of cell centres. Signed distance is 1-Lipschitz, so a cell's
value bounds every point in the cell to within half a cell diagonal: only points that the bound cannot
clear of the margin need the exact polygon test.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
GRID_CELLS = 128
"""Cells along the area's longer side: building the grid is one exact pass over ~16,000 centres (once per
area), and the bound's slack is under 1 % of the area's size."""


def inside_depth_m(points: F64, polygon: F64) -> F64:
    """Signed distance to the polygon's boundary: positive inside, negative outside [m]. points (..., 2)."""
    flat = points.reshape(-1, 2)
    px, py = flat[:, 0:1], flat[:, 1:2]
    ax, ay = polygon[:, 0], polygon[:, 1]
    nxt = np.roll(polygon, -1, axis=0)
    ex, ey = nxt[:, 0] - ax, nxt[:, 1] - ay
    rx, ry = px - ax, py - ay  # (P, E): from each edge's start to each point
    u = np.clip((rx * ex + ry * ey) / np.maximum(ex * ex + ey * ey, 1e-12), 0.0, 1.0)
    qx, qy = rx - u * ex, ry - u * ey
    dist = np.sqrt(np.min(qx * qx + qy * qy, axis=1))
    straddles = (ay > py) != (nxt[:, 1] > py)
    crosses = straddles & (px < ax + ex * ry / np.where(ey == 0, 1e-12, ey))
    inside = np.count_nonzero(crosses, axis=1) % 2 == 1
    return np.asarray(np.where(inside, dist, -dist).reshape(points.shape[:-1]), dtype=np.float64)


@dataclass(frozen=True)
class AreaField:
    polygon: F64
    """[m; local ENU], shape (V, 2)"""
    x0_m: float
    """West edge of the grid [m; local ENU]"""
    y0_m: float
    """South edge of the grid [m; local ENU]"""
    cell_m: float
    depth_m: F64
    """Exact signed distance at each cell centre [m], shape (rows north, columns east)."""

    @property
    def slack_m(self) -> float:
        """The farthest a point can be from its cell's centre [m]."""
        return self.cell_m * math.sqrt(0.5)

    def depth_below(self, points: F64, level_m: float) -> F64:
        """Signed depth [m] of each point, exact wherever it is below ``level_m``; elsewhere a lower bound
        that is itself at least ``level_m``. points (..., 2)."""
        flat = points.reshape(-1, 2)
        col = np.floor((flat[:, 0] - self.x0_m) / self.cell_m)
        row = np.floor((flat[:, 1] - self.y0_m) / self.cell_m)
        rows, cols = self.depth_m.shape
        on_grid = (col >= 0) & (col < cols) & (row >= 0) & (row < rows)
        bound = np.full(len(flat), -np.inf)
        bound[on_grid] = self.depth_m[row[on_grid].astype(np.intp), col[on_grid].astype(np.intp)]
        bound[on_grid] -= self.slack_m * (1 + 1e-9)
        unsure = bound < level_m
        bound[unsure] = inside_depth_m(flat[unsure], self.polygon)
        return bound.reshape(points.shape[:-1])


def area_field(polygon: F64) -> AreaField:
    """The grid for a show area, cached: a planner sees the same few areas edit after edit."""
    poly = np.ascontiguousarray(polygon, dtype=np.float64)
    return _field(poly.tobytes(), poly.shape[0])


@functools.lru_cache(maxsize=32)
def _field(raw: bytes, n: int) -> AreaField:
    polygon = np.frombuffer(raw, dtype=np.float64).reshape(n, 2).copy()
    lo, hi = polygon.min(axis=0), polygon.max(axis=0)
    cell = max(float((hi - lo).max()) / GRID_CELLS, 1e-3)
    x0, y0 = lo - cell  # one cell of border: points just outside are settled by the grid too
    cols = int(np.ceil((hi[0] - x0) / cell)) + 2
    rows = int(np.ceil((hi[1] - y0) / cell)) + 2
    cx = x0 + (np.arange(cols) + 0.5) * cell
    cy = y0 + (np.arange(rows) + 0.5) * cell
    centres = np.stack(np.meshgrid(cx, cy), axis=-1)
    return AreaField(polygon, float(x0), float(y0), cell, inside_depth_m(centres, polygon))
