"""The straightforward reference: centralised SCP in cvxpy + Clarabel, every pair in Python loops.

This is the anchor the issue measures against (about 7 s for 24 vessels here). It rebuilds the whole
problem every iteration and constrains all N(N−1)/2 pairs at every step.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]


def reference_scp(
    start: F64,
    end: F64,
    duration_s: float,
    *,
    steps: int = 60,
    r_safe: float = 1.0,
    v_max: float = 0.8,
    a_max: float = 0.3,
    max_iter: int = 10,
    tol: float = 0.02,
) -> tuple[F64, int]:
    from wow_planner.motion.profiles import progress
    from wow_planner.motion.scp.seed import keep_right

    n = len(start)
    dt = duration_s / steps
    t = np.linspace(0.0, duration_s, steps + 1)
    # Same initial guess as ours, so the comparison is of the SCP machinery alone. (From straight lines the
    # antipodal swap's hyperplanes are degenerate: every vessel is at the centre at the same instant.)
    prev = keep_right(
        start, end, t, progress(t / duration_s, "min-jerk", 1.0), r_safe * 1.05, 24, v_max * 0.75, a_max * 0.6
    )
    it = 0
    for it in range(1, max_iter + 1):
        p = [cp.Variable((steps + 1, 2)) for _ in range(n)]
        cons = []
        cost = 0
        for i in range(n):
            cons += [p[i][0] == start[i], p[i][1] == start[i], p[i][-1] == end[i], p[i][-2] == end[i]]
            vel = p[i][1:] - p[i][:-1]
            acc = p[i][2:] - 2 * p[i][1:-1] + p[i][:-2]
            cons += [cp.norm(vel, axis=1) <= v_max * dt, cp.norm(acc, axis=1) <= a_max * dt * dt]
            cost += cp.sum_squares(acc) / dt**3
        slacks = []
        for i in range(n):
            for j in range(i + 1, n):
                d = prev[i, 2:-2] - prev[j, 2:-2]
                nrm = np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-9)
                # L1-penalised slack keeps the problem feasible while the iterate still collides.
                s_ij = cp.Variable(len(d), nonneg=True)
                slacks.append(s_ij)
                rel = p[i][2:-2] - p[j][2:-2]
                cons.append(cp.sum(cp.multiply(d / nrm, rel), axis=1) + s_ij >= r_safe)
        prob = cp.Problem(cp.Minimize(cost + 1e3 * cp.sum(cp.hstack(slacks))), cons)
        prob.solve(solver=cp.CLARABEL)
        if prob.status not in ("optimal", "optimal_inaccurate"):
            raise RuntimeError(f"reference SCP: {prob.status} at iteration {it}")
        new = np.stack([v.value for v in p])
        moved = float(np.max(np.abs(new - prev)))
        prev = new
        if moved < tol:
            break
    return prev, it
