"""The validator a competent numpy user writes for a sampled show, shared by the planner and compile benches.

Per step: chord speed, second-difference acceleration and yaw rate against the limits; the show area as
its bounding box less the margin (the benches' areas are axis-aligned squares, where that is exact); every
pair's distance at every sample, broadcast in blocks of 200 samples. What it leaves out against ours: the
curve between the samples (exact speed and acceleration of the flown Hermite, the chords' closest approach
and the curve's bow), thrust by body direction with drag, and naming the spans and clips of each breach.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from wow_planner.motion.limits import Limits

F64 = npt.NDArray[np.float64]


def reference_validate(pos_m: F64, heading_rad: F64, dt_s: float, lim: Limits) -> int:
    """Breaches in a show sampled every dt_s: positions (n, T, 2) [m; ENU], headings (n, T) [rad]."""
    step = np.diff(pos_m, axis=1) / dt_s
    speed = np.hypot(step[..., 0], step[..., 1])
    acc = np.diff(step, axis=1) / dt_s
    yaw = np.abs(np.diff(heading_rad, axis=1)) / dt_s
    bad = int(
        (speed > lim.max_speed_mps).sum() + (np.hypot(acc[..., 0], acc[..., 1]) > lim.max_accel_mps2).sum()
    )
    bad += int((yaw > lim.max_yaw_rate_radps).sum())
    lo, hi = lim.area_m.min(axis=0) + lim.area_margin_m, lim.area_m.max(axis=0) - lim.area_margin_m
    bad += int(((pos_m < lo) | (pos_m > hi)).any(axis=-1).sum())
    n = pos_m.shape[0]
    upper = np.triu(np.ones((n, n), dtype=bool), 1)
    block = max(1, min(200, 4_000_000 // (n * n)))  # samples per broadcast: about 4 M pair distances
    for k in range(0, pos_m.shape[1], block):
        blk = pos_m[:, k : k + block]
        d = blk[:, None] - blk[None, :]
        close = np.hypot(d[..., 0], d[..., 1]) < lim.separation_m
        bad += int((close & upper[..., None]).sum())
    return bad
