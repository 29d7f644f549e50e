"""The reference MPC: cvxpy as its documentation teaches for MPC, the problem built once with Parameters.

The same plan as the agent's (the nine-state model with the thrusters' lag, the same linearisation and
second-order hold from ``Mpc.linearise``, the same weights, terminal factor, thrust rows |B⁺u| ≤ 0.95·T and
OSQP tolerances; up to 4000 iterations where ours allows 400), written as a cvxpy problem whose dynamics
matrices, offsets, initial state and reference are ``cp.Parameter``s. The problem is DPP, so cvxpy
compiles it once and each tick only sets the parameters and re-solves with OSQP warm-started
(``warm_start=True``). What it leaves out: the agent's
fallback on a failed solve and the allocation's saturation handling (both negligible in time).
"""

from __future__ import annotations

import math

import numpy as np
from wow_proto.vessel import REFERENCE_VESSEL as V
from wow_vessel.control.mpc import NU, NX, Mpc
from wow_vessel.control.reference import horizon_reference

F64 = np.ndarray


def pose(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A 5 m circle at 0.4 m/s, bow along the tangent's normal: the bench's reference path."""
    a = 0.08 * t
    return 5 * np.cos(a), 5 * np.sin(a), np.full_like(t, math.pi / 2)


class CvxpyMpc:
    def __init__(self, mpc: Mpc) -> None:
        import cvxpy as cp

        self.cp, self.mpc = cp, mpc
        cfg, n = mpc.cfg, mpc.cfg.horizon
        self.a = [cp.Parameter((NX, NX)) for _ in range(n)]
        self.b = [cp.Parameter((NX, NU)) for _ in range(n)]
        self.c = cp.Parameter((n, NX))
        self.x0 = cp.Parameter(NX)
        self.x_ref = cp.Parameter((n + 1, NX))
        self.u_ref = cp.Parameter((n, NU))
        self.x = cp.Variable((n + 1, NX))
        self.u = cp.Variable((n, NU))
        q = np.sqrt(np.array(cfg.q))
        r = np.sqrt(np.array(cfg.r))
        cost = cp.sum_squares(cp.multiply(q, self.x[:n] - self.x_ref[:n]))
        cost += cfg.terminal_factor * cp.sum_squares(cp.multiply(q, self.x[n] - self.x_ref[n]))
        cost += cp.sum_squares(cp.multiply(r, self.u - self.u_ref))
        t_lim = mpc.t_max * cfg.thrust_margin
        cons = [self.x[0] == self.x0, cp.abs(self.u @ mpc.b_pinv.T) <= t_lim]
        cons += [self.x[k + 1] == self.a[k] @ self.x[k] + self.b[k] @ self.u[k] + self.c[k] for k in range(n)]
        self.problem = cp.Problem(cp.Minimize(cost), cons)
        assert self.problem.is_dpp()

    def solve(self, x0: F64, x_ref: F64, tau_ref: F64) -> F64:
        """The first wrench of the plan [N, N, N·m] (x0, x_ref already augmented as the agent's)."""
        a_d, b_d, c = self.mpc.linearise(x_ref, tau_ref, None)
        for k in range(self.mpc.cfg.horizon):
            self.a[k].value, self.b[k].value = a_d[k], b_d[k]
        self.c.value, self.x0.value, self.x_ref.value, self.u_ref.value = c, x0, x_ref, tau_ref
        # cvxpy's canonical form scales the problem differently from ours, so OSQP may need more
        # iterations for the same tolerance there: give it ten times ours rather than call it a failure.
        self.problem.solve(
            solver=self.cp.OSQP, warm_start=True, eps_abs=1e-4, eps_rel=1e-4, polish=False, max_iter=4000
        )
        if self.problem.status not in ("optimal", "optimal_inaccurate") or self.u.value is None:
            raise RuntimeError(f"the cvxpy reference failed: {self.problem.status}")
        return np.asarray(self.u.value[0], dtype=np.float64)


def ticks(count: int = 40) -> list[tuple[F64, F64, F64]]:
    """The inputs of `count` control ticks along the bench's path, augmented as the agent's plan is."""
    mpc = Mpc(V)
    n, dt = mpc.cfg.horizon, mpc.cfg.dt_s
    x = np.array([5.0, 0, math.pi / 2, 0, 0, 0])
    out = []
    for k in range(count):
        x_ref, tau_ref = horizon_reference(pose, k * dt, n, dt, mpc.model)
        x0, x_ref9 = mpc.augment(x, x_ref, tau_ref)
        out.append((x0, x_ref9, tau_ref))
        x = x_ref[1]
    return out
