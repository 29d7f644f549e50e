"""The worst-case antipodal swap: N vessels on a circle, each to its opposite point through the centre."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class SwapScenario:
    start_m: F64
    end_m: F64
    radius_m: float
    duration_s: float


def antipodal_swap(
    n: int, r_safe_m: float = 1.0, v_max_mps: float = 0.8, spacing: float = 2.0
) -> SwapScenario:
    """Neighbours start `spacing`·R_safe apart; the duration lets the diameter be crossed at 40 % of v_max."""
    chord = spacing * r_safe_m
    radius = max(chord / (2 * math.sin(math.pi / n)), 2 * r_safe_m) if n > 1 else 2 * r_safe_m
    angles = 2 * math.pi * np.arange(n) / n
    start = radius * np.stack([np.cos(angles), np.sin(angles)], -1)
    duration = 2 * radius / (0.4 * v_max_mps)
    return SwapScenario(start, -start, radius, duration)
