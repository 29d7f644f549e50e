"""Signed distance to the show area: how far outside its polygon a point is."""

from __future__ import annotations

import numpy as np


def outside_by_m(x_m: float, y_m: float, polygon_xy: list[tuple[float, float]]) -> float:
    """Distance to the boundary [m], positive outside the polygon and negative inside."""
    pts = np.asarray(polygon_xy, dtype=np.float64)
    a, b = pts, np.roll(pts, -1, axis=0)
    p = np.array([x_m, y_m])
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12), 0, 1)
    dist = float(np.min(np.hypot(*(a + t[:, None] * ab - p).T)))
    # Even-odd ray cast towards +x.
    crosses = (a[:, 1] > y_m) != (b[:, 1] > y_m)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = a[:, 0] + (y_m - a[:, 1]) * ab[:, 0] / ab[:, 1]
    inside = int(np.count_nonzero(crosses & (x_at > x_m))) % 2 == 1
    return -dist if inside else dist
