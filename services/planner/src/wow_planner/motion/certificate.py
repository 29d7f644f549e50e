"""Certify a trajectory: minimum separation over continuous time, maximum speed and acceleration.

Between two samples each vessel is taken to move along the chord, and the closest approach of two chords is
solved exactly. Real motion bows away from the chord by at most |a|·dt²/8, so that bound is subtracted: the
reported separation is a lower bound over continuous time, not only at the samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from wow_proto.spatial import chord_pairs, segment_closest

from wow_planner.motion.trajectory import Trajectory

__all__ = ["Certificate", "certify", "interval_pairs", "segment_closest"]

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]


@dataclass(frozen=True)
class Certificate:
    min_separation_m: float
    """Lower bound of the closest approach of any two vessels over continuous time [m]."""
    min_sample_separation_m: float
    """Closest approach at the samples themselves [m]."""
    max_speed_mps: float
    """Largest speed between samples [m/s]."""
    max_accel_mps2: float
    """Largest acceleration [m/s²]."""
    closest_pair: tuple[int, int] | None
    closest_time_s: float | None
    """When the closest approach happens [s]."""

    def satisfies(self, separation_m: float, speed_mps: float, accel_mps2: float, tol: float = 1e-6) -> bool:
        return (
            self.min_separation_m >= separation_m - tol
            and self.max_speed_mps <= speed_mps + tol
            and self.max_accel_mps2 <= accel_mps2 + tol
        )


def interval_pairs(traj: Trajectory, radius_m: float) -> tuple[I64, I64, I64, F64]:
    """Candidate pairs per interval and their chord closest approach: (i, j, k, distance)."""
    return chord_pairs(traj.pos_m, radius_m)


def _bow_m(traj: Trajectory) -> F64:
    """Per vessel, the largest sideways bow of its motion away from a chord [m], shape (N,)."""
    if traj.pos_m.shape[1] < 3:
        return np.zeros(traj.n_vessels)
    acc = traj.step_accel_mps2()
    return np.asarray(
        np.max(np.hypot(acc[..., 0], acc[..., 1]), axis=1) * traj.dt_s**2 / 8.0, dtype=np.float64
    )


def certify(
    traj: Trajectory,
    *,
    near_m: float = 5.0,
    accel_bound_mps2: F64 | None = None,
    speed_bound_mps: float | None = None,
) -> Certificate:
    """Certificate of a trajectory. Pairs farther than near_m never set the minimum when a nearer one exists.

    ``accel_bound_mps2`` (per vessel) and ``speed_bound_mps`` are exact bounds of the continuous motion when
    the caller knows them (a cubic spline's are at its knots); otherwise they are estimated from the samples.
    """
    vel = traj.step_velocity_mps()
    acc = traj.step_accel_mps2()
    sampled_speed = float(np.max(np.hypot(vel[..., 0], vel[..., 1]))) if vel.size else 0.0
    max_speed = sampled_speed if speed_bound_mps is None else max(sampled_speed, speed_bound_mps)
    if accel_bound_mps2 is not None:
        max_accel = float(np.max(accel_bound_mps2, initial=0.0))
    else:
        max_accel = float(np.max(np.hypot(acc[..., 0], acc[..., 1]))) if acc.size else 0.0
    i, j, k, dist = interval_pairs(traj, near_m)
    if len(dist) == 0:
        return Certificate(float(near_m), float(near_m), max_speed, max_accel, None, None)
    bow = _bow_m(traj) if accel_bound_mps2 is None else accel_bound_mps2 * traj.dt_s**2 / 8.0
    lower = dist - bow[i] - bow[j]
    worst = int(np.argmin(lower))
    d_samples = np.hypot(*(traj.pos_m[i, k] - traj.pos_m[j, k]).T)
    return Certificate(
        min_separation_m=float(lower[worst]),
        min_sample_separation_m=float(np.min(d_samples)),
        max_speed_mps=max_speed,
        max_accel_mps2=max_accel,
        closest_pair=(int(i[worst]), int(j[worst])),
        closest_time_s=float(traj.t_s[k[worst]]),
    )
