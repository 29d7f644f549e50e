"""Disturbance estimation and wave compensation at IMU rate (acceleration feedforward).

The accelerometer measures what the hull actually does, waves included, one sample after it happens. With
the wrench the thrusters deliver known from the commands sent (first-order lag), the force the model does
not explain is, in the body frame,

    d = M·(a − b_a) − τ_delivered + D(ν)·ν.

It splits in two. The slow part (wind, current, the mean of everything) goes to the MPC as a known world
force, so the plan leans into it. The fast part, the wave band, changes too quickly for a 10 Hz plan; it is
cancelled directly at 100 Hz, led by the thruster lag. In the body frame the correction does not depend on
the heading estimate at all: a heading error rotates the estimate into the world and back out again.

The fast estimate is smoothed over a few samples on purpose: cancelling every last wobble leaves the boat so
still that the filter, which has no compass, has no accelerations left to see its heading in. The smoothing
lets the short, high-frequency part of the wave motion through, which costs millimetres of position and
buys heading observability (measured in SITL: see bench/RESULTS.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from wow_vessel.control.model import ControlModel

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class WaveConfig:
    smooth_s: float = 0.06
    """Time constant of the fast force estimate [s]."""
    slow_s: float = 1.5
    """Time constant of the slow force handed to the MPC [s]."""
    lead_s: float = 0.1
    """Prediction horizon of the correction, the thruster lag [s]."""
    gain: float = 1.0
    """Fraction of the fast force cancelled [1]."""
    limit_n: float = 40.0
    """Bound on any force estimate and on the correction [N]."""


def _rot(psi: float, vec: F64) -> F64:
    c, s = math.cos(psi), math.sin(psi)
    return np.array([c * vec[0] - s * vec[1], s * vec[0] + c * vec[1]])


class WaveCompensator:
    def __init__(self, model: ControlModel, b_alloc: F64, thruster_lag_s: float, cfg: WaveConfig | None = None):
        self.model, self.b_alloc, self.lag_s = model, b_alloc, thruster_lag_s
        self.cfg = cfg or WaveConfig()
        self.delivered = np.zeros(3)
        """Wrench the thrusters deliver now [N, N, N·m; body]."""
        self.fast_w = np.zeros(2)
        """Smoothed total external force [N; ENU]."""
        self.slow_w = np.zeros(2)
        """Its slow part, for the MPC [N; ENU]."""
        self._band_prev = np.zeros(2)
        self._band_rate = np.zeros(2)

    def sent(self, thrust_n: F64, dt_s: float) -> None:
        """Record the thrusts commanded for the next dt_s."""
        target = self.b_alloc @ thrust_n
        self.delivered = target + (self.delivered - target) * math.exp(-dt_s / self.lag_s)

    def observe(self, accel_b: F64, nu_b: F64, heading_rad: float, dt_s: float) -> None:
        """Feed one bias-corrected accelerometer sample [m/s²; body] with the body velocity [m/s]."""
        m = self.model
        u, v = float(nu_b[0]), float(nu_b[1])
        damping = np.array([m.dl * u + m.dq * abs(u) * u, m.dl * v + m.dq * abs(v) * v])
        force_b = np.array([m.m11 * accel_b[0], m.m22 * accel_b[1]]) - self.delivered[:2] + damping
        force_w = np.clip(_rot(heading_rad, force_b), -self.cfg.limit_n, self.cfg.limit_n)
        self.fast_w += (1.0 - math.exp(-dt_s / self.cfg.smooth_s)) * (force_w - self.fast_w)
        self.slow_w += (1.0 - math.exp(-dt_s / self.cfg.slow_s)) * (force_w - self.slow_w)
        band = self.fast_w - self.slow_w
        self._band_rate = (band - self._band_prev) / dt_s
        self._band_prev = band

    def correction(self, heading_rad: float) -> F64:
        """The body wrench to add to the plan's so the wave band is cancelled [N, N, N·m]."""
        predicted_w = self._band_prev + self.cfg.lead_s * self._band_rate
        force_b = -self.cfg.gain * _rot(-heading_rad, predicted_w)
        limit = self.cfg.limit_n
        return np.array([*np.clip(force_b, -limit, limit), 0.0])
