"""The initial guess: straight lines that keep right around the vessels they would meet.

Every vessel in a conflict bends its path to its right by A·sin(π·s), growing A round by round until no
conflicts remain. In a symmetric crossing everybody turns the same way, which turns the crossing into a
roundabout; a vessel with nobody in its way keeps its straight line.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from wow_planner.motion.certificate import interval_pairs
from wow_planner.motion.trajectory import Trajectory

F64 = npt.NDArray[np.float64]


def keep_right(
    start: F64,
    end: F64,
    t_s: F64,
    progress: F64,
    r_required_m: float,
    rounds: int,
    v_max_mps: float,
    a_max_mps2: float,
) -> F64:
    """Knot positions (N, K+1, 2) from start to end along `progress` (K+1,) with conflict-driven detours.

    No detour grows past what the vessel's speed and acceleration limits allow, so the seed is always
    dynamically feasible (a conflict the detour cannot fix is left to the QPs).
    """
    delta = end - start
    length = np.hypot(delta[:, 0], delta[:, 1])
    right = np.zeros_like(delta)
    moving = length > 1e-9
    right[moving] = np.stack([delta[moving, 1], -delta[moving, 0]], -1) / length[moving, None]
    bend = np.sin(np.pi * progress)
    amp = np.zeros(len(start))
    pos = _path(start, delta, right, progress, bend, amp)
    for _ in range(rounds):
        i, j, _k, dist = interval_pairs(Trajectory.from_positions(t_s, pos), r_required_m)
        hit = dist < r_required_m
        involved = np.zeros(len(start), dtype=bool)
        involved[i[hit]] = involved[j[hit]] = True
        involved &= moving
        if not involved.any():
            break
        grown = amp.copy()
        grown[involved] = amp[involved] * 1.5 + 0.5 * r_required_m
        ok = _within_limits(_path(start, delta, right, progress, bend, grown), t_s, v_max_mps, a_max_mps2)
        if not (involved & ok).any():
            break
        amp = np.where(ok, grown, amp)
        pos = _path(start, delta, right, progress, bend, amp)
    return pos


_DIRS = np.array([[np.cos(a), np.sin(a)] for a in np.arange(4) * np.pi / 4])


def _within_limits(pos: F64, t_s: F64, v_max_mps: float, a_max_mps2: float) -> npt.NDArray[np.bool_]:
    """Inside the same octagons the QP enforces (face distance limit·cos(π/8)), per vessel."""
    dt = float(t_s[1] - t_s[0])
    face = np.cos(np.pi / 8)
    v = np.abs(np.einsum("nkc,mc->nkm", np.diff(pos, axis=1) / dt, _DIRS))
    a = np.abs(np.einsum("nkc,mc->nkm", np.diff(pos, n=2, axis=1) / dt**2, _DIRS))
    return np.asarray((v.max(axis=(1, 2)) <= v_max_mps * face) & (a.max(axis=(1, 2)) <= a_max_mps2 * face))


def _path(start: F64, delta: F64, right: F64, progress: F64, bend: F64, amp: F64) -> F64:
    return (
        start[:, None, :]
        + progress[None, :, None] * delta[:, None, :]
        + (amp[:, None] * bend[None, :])[..., None] * right[:, None, :]
    )
