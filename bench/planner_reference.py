"""The reference SCP: centralised, in cvxpy + Clarabel, as a competent cvxpy user writes it.

Every iteration linearises the separation of the pairs that can meet (the same spatial hash as ours,
within R + 2√2·trust of each other at the previous iterate, so no pair outside can collide inside the trust
region) into one vectorised constraint with an L1-penalised slack; the problem is built once per iteration
(the near set changes from one to the next; with the normals as `cp.Parameter`s cvxpy's DPP
canonicalisation of parameter × variable needed over 11 GB at N = 24, so constants it is). Speed and
acceleration are second-order cones on one stacked position variable. The knots keep R plus the sagitta a
chord can lose between knots at the relative speed 2·v_max, so the continuous-time separation holds.

The seed is ours (`keep_right`; from straight lines the antipodal swap's hyperplanes are degenerate), so the
comparison is of the SCP machinery alone. The result is certified like ours; a plan that breaks the limits is
reported as not verified, never as a win.
"""

from __future__ import annotations

import math

import cvxpy as cp
import numpy as np
import numpy.typing as npt
import scipy.sparse as sp
from wow_proto.spatial import candidate_pairs

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]


def _differences(n: int, knots: int, order: int) -> sp.csr_matrix:
    """Block-diagonal forward differences of the given order, one block per vessel."""
    d = sp.eye(knots, format="csr")
    for _ in range(order):
        d = (d[1:] - d[:-1]).tocsr()
    return sp.block_diag([d] * n, format="csr")


def _problem(
    prev: F64, i: I64, j: I64, k: I64, start: F64, end: F64, lim: dict[str, float]
) -> tuple[cp.Problem, cp.Variable]:
    """One iteration's convex problem about the previous iterate `prev` (n, knots, 2): the near pairs'
    separation linearised with constant normals, the dynamics as cones on one stacked variable."""
    n, knots = prev.shape[:2]
    dt = lim["dt"]
    p = cp.Variable((n * knots, 2))
    vel = _differences(n, knots, 1) @ p
    acc = _differences(n, knots, 2) @ p
    first = np.arange(n) * knots
    d = prev[i, k] - prev[j, k]
    normals = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-9)
    cons = [
        p[first] == start,
        p[first + 1] == start,
        p[first + knots - 1] == end,
        p[first + knots - 2] == end,
        cp.norm(vel, axis=1) <= lim["v_max"] * dt,
        cp.norm(acc, axis=1) <= lim["a_max"] * dt * dt,
        cp.abs(p - prev.reshape(-1, 2)) <= lim["trust"],
    ]
    cost = cp.sum_squares(acc) / dt**3
    if len(i):
        slack = cp.Variable(len(i), nonneg=True)
        rel = p[i * knots + k] - p[j * knots + k]
        cons.append(cp.sum(cp.multiply(normals, rel), axis=1) + slack >= lim["r_keep"])
        cost = cost + 1e3 * cp.sum(slack)
    return cp.Problem(cp.Minimize(cost), cons), p


def reference_scp(
    start: F64,
    end: F64,
    duration_s: float,
    *,
    steps: int = 60,
    r_safe: float = 1.0,
    v_max: float = 0.8,
    a_max: float = 0.3,
    trust_m: float = 3.0,
    max_iter: int = 40,
    tol: float = 0.02,
) -> tuple[F64, int]:
    """Knots (n, steps + 1, 2) [m; ENU] and the iterations used."""
    from wow_planner.motion.profiles import progress
    from wow_planner.motion.scp.seed import keep_right

    n, knots = len(start), steps + 1
    dt = duration_s / steps
    t = np.linspace(0.0, duration_s, knots)
    prev = keep_right(
        start, end, t, progress(t / duration_s, "min-jerk", 1.0), r_safe * 1.05, 24, v_max * 0.75, a_max * 0.6
    )
    sagitta = (2 * v_max * dt) ** 2 / (8 * r_safe)
    lim = {"dt": dt, "v_max": v_max, "a_max": a_max, "trust": trust_m, "r_keep": r_safe + sagitta}
    it = 0
    for it in range(1, max_iter + 1):
        i, j, k = candidate_pairs(prev, r_safe + 2 * math.sqrt(2) * trust_m)
        inner = (k >= 2) & (k <= steps - 2)  # the end knots are fixed
        problem, p = _problem(prev, i[inner], j[inner], k[inner], start, end, lim)
        problem.solve(solver=cp.CLARABEL)
        if problem.status not in ("optimal", "optimal_inaccurate") or p.value is None:
            raise RuntimeError(f"reference SCP: {problem.status} at iteration {it}")
        new = np.asarray(p.value).reshape(n, knots, 2)
        moved = float(np.max(np.abs(new - prev)))
        prev = new
        if moved < tol:
            break
    return prev, it
