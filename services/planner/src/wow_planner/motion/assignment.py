"""Which vessel goes where: LSAP with squared Euclidean cost, pinned pairs, and the clearance guarantee.

For synchronised straight-line motion with an LSAP assignment under squared-distance cost, the trajectories
keep at least d_min = √2·δ/2 apart, where δ is the smallest distance between any two crafts within the start
or within the end positions (Turpin et al., CAPT).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.optimize import linear_sum_assignment
from scipy.spatial import cKDTree

F64 = npt.NDArray[np.float64]


class AssignmentError(ValueError):
    """Pins conflict, or the formations have different sizes."""


@dataclass(frozen=True)
class Assignment:
    target: npt.NDArray[np.intp]
    """target[i] = end slot of the vessel in start slot i."""
    delta_m: float
    """Smallest distance between two crafts within the start or the end positions [m]."""
    d_min_m: float
    """Guaranteed clearance of synchronised straight-line motion, √2·δ/2 [m]."""
    required_m: float
    """Hull diameter plus buffer [m]."""
    pinned: bool = False
    """Pins make the assignment sub-optimal, and the guarantee needs an optimal one."""

    @property
    def guaranteed(self) -> bool:
        return not self.pinned and self.d_min_m >= self.required_m

    @property
    def warning(self) -> str | None:
        if self.guaranteed:
            return None
        if self.pinned:
            return (
                "pinned pairs void the straight-line guarantee; the transition is checked or planned with SCP"
            )
        return (
            f"straight-line clearance guarantee fails: d_min = {self.d_min_m:.3f} m"
            f" < {self.required_m:.3f} m "
            f"(closest crafts {self.delta_m:.3f} m apart); use SCP or spread the formations"
        )


def min_pair_distance(points: F64) -> float:
    if len(points) < 2:
        return math.inf
    dist, _ = cKDTree(points).query(points, k=2)
    return float(np.min(dist[:, 1]))


def clearance_guarantee(start: F64, end: F64) -> tuple[float, float]:
    """δ and d_min = √2·δ/2 for two formations [m]."""
    delta = min(min_pair_distance(start), min_pair_distance(end))
    return delta, math.sqrt(2.0) * delta / 2.0


def assign(start: F64, end: F64, required_m: float, pins: list[tuple[int, int]] | None = None) -> Assignment:
    """LSAP minimising Σ‖start_i − end_σ(i)‖², honouring pinned (start slot, end slot) pairs."""
    n = len(start)
    if end.shape != start.shape:
        raise AssignmentError(f"start has {n} slots, end has {len(end)}")
    target = np.full(n, -1, dtype=np.intp)
    for a, b in pins or []:
        if not (0 <= a < n and 0 <= b < n):
            raise AssignmentError(f"pin ({a}, {b}) is outside 0…{n - 1}")
        if target[a] != -1 or b in target:
            raise AssignmentError(f"pin ({a}, {b}) conflicts with another pin")
        target[a] = b
    free_rows = np.flatnonzero(target == -1)
    free_cols = np.setdiff1d(np.arange(n), target[target >= 0])
    if len(free_rows):
        d = start[free_rows, None, :] - end[None, free_cols, :]
        rows, cols = linear_sum_assignment(np.einsum("ijk,ijk->ij", d, d))
        target[free_rows[rows]] = free_cols[cols]
    delta, d_min = clearance_guarantee(start, end)
    return Assignment(target, delta, d_min, required_m, pinned=bool(pins))
