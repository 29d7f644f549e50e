"""Reference trajectories for the controller: from world-frame poses to body-frame states and the
feedforward wrench (inverse dynamics), over the MPC horizon."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from wow_vessel.control.model import ControlModel

F64 = npt.NDArray[np.float64]
PoseFn = Callable[[F64], tuple[F64, F64, F64]]
"""times [s] → (x [m], y [m], heading [rad]) arrays."""


def _rate(a: F64, dt_s: float) -> F64:
    """Central differences inside, one-sided at the ends (np.gradient, without its overhead)."""
    out = np.empty_like(a)
    out[1:-1] = (a[2:] - a[:-2]) / (2 * dt_s)
    out[0], out[-1] = (a[1] - a[0]) / dt_s, (a[-1] - a[-2]) / dt_s
    return out


def horizon_reference(
    pose: PoseFn, t0_s: float, horizon: int, dt_s: float, model: ControlModel
) -> tuple[F64, F64]:
    """x_ref (N+1, 6) and τ_ref (N, 3) sampled from a pose function, by finite differences."""
    t = np.asarray(t0_s + dt_s * np.arange(-1, horizon + 2), dtype=np.float64)
    x, y, psi = pose(t)
    psi = np.asarray(np.unwrap(psi), dtype=np.float64)
    vx, vy, r = _rate(x, dt_s), _rate(y, dt_s), _rate(psi, dt_s)
    c, s = np.cos(psi), np.sin(psi)
    states = np.stack([x, y, psi, c * vx + s * vy, -s * vx + c * vy, r], axis=1)
    nu_dot = np.stack([_rate(states[:, k], dt_s) for k in (3, 4, 5)], axis=1)
    tau = model.inverse(states[1 : horizon + 1, 3:6], nu_dot[1 : horizon + 1])
    return states[1 : horizon + 2], tau
