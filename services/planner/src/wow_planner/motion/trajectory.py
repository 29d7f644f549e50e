"""Fleet trajectories sampled on a common time grid."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline
from wow_proto.flight import Curves

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Trajectory:
    t_s: F64
    """Sample times [s; show time], shape (K,), uniformly spaced."""
    pos_m: F64
    """Positions [m; local ENU], shape (N, K, 2)."""
    heading_rad: F64
    """Headings [rad; ENU, unwrapped], shape (N, K)."""
    vel_mps: F64 | None = None
    """Tangents of the flown curve at the samples [m/s; local ENU], (N, K, 2); None: the spline's."""
    yaw_rate_radps: F64 | None = None
    """Yaw-rate tangents [rad/s], (N, K); None: the spline's."""

    def curves(self) -> Curves:
        """The curve the vessels fly through these samples (wow_proto.flight)."""
        vel = tangents(self.pos_m, self.dt_s) if self.vel_mps is None else self.vel_mps
        yaw = tangents(self.heading_rad, self.dt_s) if self.yaw_rate_radps is None else self.yaw_rate_radps
        return Curves(self.dt_s, self.pos_m, vel, self.heading_rad, yaw)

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

    @classmethod
    def from_positions(cls, t_s: F64, pos_m: F64, heading_rad: float = np.pi / 2) -> Trajectory:
        return cls(t_s, pos_m, np.full(pos_m.shape[:2], heading_rad))


def tangents(values: F64, dt_s: float) -> F64:
    """Knot derivatives of the not-a-knot C² cubic spline through samples along axis 1 [per s]: the
    tangents a compiled show stores, so the flown curve has continuous acceleration."""
    if values.shape[1] < 4:
        return np.gradient(values, dt_s, axis=1) if values.shape[1] > 1 else np.zeros_like(values)
    t = np.arange(values.shape[1]) * dt_s
    return np.asarray(CubicSpline(t, values, axis=1)(t, 1), dtype=np.float64)
