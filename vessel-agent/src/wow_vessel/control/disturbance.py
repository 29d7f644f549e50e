"""A disturbance observer: the external force the model does not know, from its one-step prediction error.

Each tick the model predicts the body velocity the command should produce; what the boat really did, minus
that, times the mass, is force the model missed. Low-passed, rotated into the world frame, it is handed to
the MPC as a known force. The filter is fast (0.3 s) on purpose: holding a mark to centimetres means
leaning against each wave's push, not only against the mean wind and current (measured in SITL: 3 s gives
4.6 cm RMSE on a moving circle in lake-moderate, 0.2 s gives 3.7 cm, at a small cost in heading).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from wow_vessel.control.model import ControlModel

F64 = npt.NDArray[np.float64]


class DisturbanceObserver:
    def __init__(self, model: ControlModel, time_constant_s: float = 0.3, limit_n: float = 40.0) -> None:
        self.model = model
        self.tc = time_constant_s
        self.limit = limit_n
        self.force_w = np.zeros(2)
        self._prev: tuple[F64, F64] | None = None

    def update(self, x: F64, dt_s: float) -> F64:
        """Feed the newest state estimate; returns the force estimate [N; ENU]."""
        if self._prev is not None:
            x_prev, tau_prev = self._prev
            predicted = x_prev + self.model.f(x_prev, tau_prev, self.force_w) * dt_s
            dnu = (x[3:5] - predicted[3:5]) / dt_s
            residual_b = np.array([self.model.m11 * dnu[0], self.model.m22 * dnu[1]])
            residual_w = self.model.body_force_to_world(float(x[2]), residual_b)
            alpha = 1.0 - math.exp(-dt_s / self.tc)
            self.force_w = np.clip(self.force_w + alpha * residual_w, -self.limit, self.limit)
        return self.force_w

    def commanded(self, x: F64, tau: F64) -> None:
        """Record the state and the wrench applied from it, for the next prediction."""
        self._prev = (x.copy(), tau.copy())
