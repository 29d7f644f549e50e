"""The plain reference MPC: a fresh cvxpy problem every control tick."""

from __future__ import annotations

import math
import time

import numpy as np
from wow_proto.vessel import REFERENCE_VESSEL as V
from wow_vessel.control.mpc import Mpc
from wow_vessel.control.reference import horizon_reference


def pose(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a = 0.08 * t
    return 5 * np.cos(a), 5 * np.sin(a), np.full_like(t, math.pi / 2)


def reference(ticks: int = 40) -> np.ndarray:
    """The plain way: a fresh cvxpy problem every tick, linearised the same way, solved with OSQP."""
    import cvxpy as cp

    mpc = Mpc(V)
    n, dt = mpc.cfg.horizon, mpc.cfg.dt_s
    q, r = np.diag(mpc.cfg.q[:6]), np.diag(mpc.cfg.r)
    x = np.array([5.0, 0, math.pi / 2, 0, 0, 0])
    out = []
    for k in range(ticks):
        x_ref, tau_ref = horizon_reference(pose, k * dt, n, dt, mpc.model)
        t0 = time.perf_counter()
        xs = cp.Variable((n + 1, 6))
        us = cp.Variable((n, 3))
        cons = [xs[0] == x]
        cost = 0
        for i in range(n):
            a_c, b_c = (m[0] for m in mpc.model.jacobians(x_ref[i : i + 1]))
            a_d, b_d = np.eye(6) + a_c * dt, b_c * dt
            c = (
                x_ref[i]
                + mpc.model.f(x_ref[i : i + 1], tau_ref[i : i + 1])[0] * dt
                - a_d @ x_ref[i]
                - b_d @ tau_ref[i]
            )
            cons += [xs[i + 1] == a_d @ xs[i] + b_d @ us[i] + c, cp.abs(mpc.b_pinv @ us[i]) <= 19.0]
            cost += cp.quad_form(xs[i] - x_ref[i], q) + cp.quad_form(us[i] - tau_ref[i], r)
        cp.Problem(cp.Minimize(cost), cons).solve(solver=cp.OSQP)
        out.append(time.perf_counter() - t0)
        x = x_ref[1]
    return np.array(out)
