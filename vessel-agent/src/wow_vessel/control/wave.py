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
buys heading observability (measured in SITL: see bench/RESULTS.md). For the same reason only part of the
fast force is cancelled (``WaveConfig.gain``).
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
    smooth_s: float = 0.08
    """Time constant of the fast force estimate [s]."""
    slow_s: float = 1.5
    """Time constant of the slow force handed to the MPC [s]."""
    lead_s: float = 0.1
    """Prediction horizon of the correction, the thruster lag [s]."""
    gain: float = 0.75
    """Fraction of the fast force cancelled [1]. Not all of it: the wave motion left over is the only
    acceleration the compass-less filter sees its heading in. Measured in SITL (lake-moderate, 90 s, seeds
    0–5): gain 1.0 gives 1.6–1.9 cm but 0.48–1.20° of heading RMSE, all of it estimation error; 0.75 gives
    2.0–2.3 cm and 0.51–0.91°, and 0.7 gives 2.2–2.4 cm and 0.49–0.86°. Over 32 more seeds (8–39, 8 s
    pre-roll) 0.75 gives 1.95–2.50 cm, 0.6 gives 2.3–3.0 cm and 0.45 gives 2.7–3.6 cm, while the median
    heading RMSE moves only from 0.90° to 0.87° and 0.79°: what is left of the heading error is the start,
    below, not the show's excitation."""
    preshow_gain: float = 0.0
    """Fraction of the fast force cancelled while the boat is loaded or armed, waiting at its first pose
    for the start [1]. None: held still there, the filter has no acceleration to see its heading in, and its
    heading uncertainty grows the whole wait (lake-moderate: 0.6° to 1.2° in 40 s); riding the waves, it
    stays at 0.6°. The show then starts with a settled heading, and position during the show is unchanged
    (bench/vessel_heading.py: one vessel, 90 s after a 30 s pre-roll, seeds 8–26, heading RMSE median
    0.79° -> 0.65°; 24 vessels, the whole show, 0.61° -> 0.57°). Waiting, a few centimetres of wave motion
    cost nothing."""
    limit_n: float = 40.0
    """Bound on any force estimate and on the correction [N]."""


def _rot(psi: float, x: float, y: float) -> tuple[float, float]:
    c, s = math.cos(psi), math.sin(psi)
    return c * x - s * y, s * x + c * y


def _clip(value: float, limit: float) -> float:
    return min(max(value, -limit), limit)


class WaveCompensator:
    def __init__(
        self, model: ControlModel, b_alloc: F64, thruster_lag_s: float, cfg: WaveConfig | None = None
    ):
        self.model, self.b_alloc, self.lag_s = model, b_alloc, thruster_lag_s
        self.cfg = cfg or WaveConfig()
        self.delivered = np.zeros(3)
        """Wrench the thrusters deliver now [N, N, N·m; body]."""
        self.fast_w = (0.0, 0.0)
        """Smoothed total external force [N; ENU]."""
        self.slow_w = (0.0, 0.0)
        """Its slow part, for the MPC [N; ENU]."""
        self._band = (0.0, 0.0)
        self._band_rate = (0.0, 0.0)
        self._alpha: dict[float, tuple[float, float, float]] = {}

    def _alphas(self, dt_s: float) -> tuple[float, float, float]:
        """Filter gains for a step length, cached: the IMU period hardly ever changes."""
        got = self._alpha.get(dt_s)
        if got is None:
            cfg = self.cfg
            got = (
                1.0 - math.exp(-dt_s / cfg.smooth_s),
                1.0 - math.exp(-dt_s / cfg.slow_s),
                math.exp(-dt_s / self.lag_s),
            )
            if len(self._alpha) < 64:
                self._alpha[dt_s] = got
        return got

    def sent(self, thrust_n: F64, dt_s: float) -> None:
        """Record the thrusts commanded for the next dt_s."""
        target = self.b_alloc @ thrust_n
        self.delivered = target + (self.delivered - target) * self._alphas(dt_s)[2]

    def observe(self, accel_b: F64, nu_b: F64, heading_rad: float, dt_s: float) -> None:
        """Feed one bias-corrected accelerometer sample [m/s²; body] with the body velocity [m/s]."""
        m, limit = self.model, self.cfg.limit_n
        u, v = float(nu_b[0]), float(nu_b[1])
        fbx = m.m11 * float(accel_b[0]) - float(self.delivered[0]) + m.dl * u + m.dq * abs(u) * u
        fby = m.m22 * float(accel_b[1]) - float(self.delivered[1]) + m.dl * v + m.dq * abs(v) * v
        fx, fy = _rot(heading_rad, fbx, fby)
        fx, fy = _clip(fx, limit), _clip(fy, limit)
        a_fast, a_slow, _ = self._alphas(dt_s)
        self.fast_w = (
            self.fast_w[0] + a_fast * (fx - self.fast_w[0]),
            self.fast_w[1] + a_fast * (fy - self.fast_w[1]),
        )
        self.slow_w = (
            self.slow_w[0] + a_slow * (fx - self.slow_w[0]),
            self.slow_w[1] + a_slow * (fy - self.slow_w[1]),
        )
        band = (self.fast_w[0] - self.slow_w[0], self.fast_w[1] - self.slow_w[1])
        self._band_rate = ((band[0] - self._band[0]) / dt_s, (band[1] - self._band[1]) / dt_s)
        self._band = band

    @property
    def slow_force_w(self) -> F64:
        """The slow external force [N; ENU], held over the MPC's horizon."""
        return np.array(self.slow_w)

    def correction(self, heading_rad: float, gain: float | None = None) -> tuple[float, float]:
        """The body force to add to the plan's so the wave band is cancelled [N; body surge, sway];
        gain: the fraction cancelled, ``cfg.gain`` unless given [1]."""
        lead, limit = self.cfg.lead_s, self.cfg.limit_n
        gain = self.cfg.gain if gain is None else gain
        px = self._band[0] + lead * self._band_rate[0]
        py = self._band[1] + lead * self._band_rate[1]
        bx, by = _rot(-heading_rad, px, py)
        return _clip(-gain * bx, limit), _clip(-gain * by, limit)
