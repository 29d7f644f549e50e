"""Fleet trajectories sampled on a common time grid."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Trajectory:
    t_s: F64
    """Sample times [s; show time], shape (K,), uniformly spaced."""
    pos_m: F64
    """Positions [m; local ENU], shape (N, K, 2)."""
    heading_rad: F64
    """Headings [rad; ENU, unwrapped], shape (N, K)."""

    @property
    def n_vessels(self) -> int:
        return int(self.pos_m.shape[0])

    @property
    def dt_s(self) -> float:
        return float(self.t_s[1] - self.t_s[0]) if len(self.t_s) > 1 else 1.0

    def velocity_mps(self) -> F64:
        """Central-difference velocity [m/s; local ENU], shape (N, K, 2)."""
        if self.pos_m.shape[1] < 2:
            return np.zeros_like(self.pos_m)
        return np.gradient(self.pos_m, self.dt_s, axis=1)

    def step_velocity_mps(self) -> F64:
        """Velocity over each interval [m/s], shape (N, K−1, 2): what the vessel does between samples."""
        return np.diff(self.pos_m, axis=1) / self.dt_s

    def step_accel_mps2(self) -> F64:
        """Acceleration between intervals [m/s²], shape (N, K−2, 2)."""
        return np.diff(self.pos_m, n=2, axis=1) / self.dt_s**2

    def yaw_rate_radps(self) -> F64:
        return (
            np.gradient(self.heading_rad, self.dt_s, axis=1)
            if self.heading_rad.shape[1] > 1
            else 0 * self.heading_rad
        )

    @classmethod
    def from_positions(cls, t_s: F64, pos_m: F64, heading_rad: float = np.pi / 2) -> Trajectory:
        return cls(t_s, pos_m, np.full(pos_m.shape[:2], heading_rad))
