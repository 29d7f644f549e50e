"""The reference SCP: centralised, in cvxpy + Clarabel, as a competent cvxpy user writes it.

Every iteration linearises the separation of the pairs that can meet (the same spatial hash as ours,
within R + 2√2·trust of each other at the previous iterate, so no pair outside can collide inside the trust
region) into one vectorised constraint with an L1-penalised slack. The problem is built once per pair
structure: the hyperplane normals and the trust centre are `cp.Parameter`s, and an iteration whose near
(pair, step) set is the one before only updates them (DPP), so cvxpy does not recompile. Speed and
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


class _Structure:
    """One cvxpy problem for one set of constrained (vessel, vessel, step) triples."""

    def __init__(
        self, n: int, knots: int, rows_i: I64, rows_j: I64, start: F64, end: F64, lim: dict[str, float]
    ) -> None:
        dt = lim["dt"]
        self.p = cp.Variable((n * knots, 2))
        self.normals = cp.Parameter((len(rows_i), 2))
        self.centre = cp.Parameter((n * knots, 2))
        vel = _differences(n, knots, 1) @ self.p
        acc = _differences(n, knots, 2) @ self.p
        first = np.arange(n) * knots
        slack = cp.Variable(len(rows_i), nonneg=True)
        rel = self.p[rows_i] - self.p[rows_j]
        cons = [
            self.p[first] == start,
            self.p[first + 1] == start,
            self.p[first + knots - 1] == end,
            self.p[first + knots - 2] == end,
            cp.norm(vel, axis=1) <= lim["v_max"] * dt,
            cp.norm(acc, axis=1) <= lim["a_max"] * dt * dt,
            cp.abs(self.p - self.centre) <= lim["trust"],
            cp.sum(cp.multiply(self.normals, rel), axis=1) + slack >= lim["r_keep"],
        ]
        cost = cp.sum_squares(acc) / dt**3 + 1e3 * cp.sum(slack)
        self.problem = cp.Problem(cp.Minimize(cost), cons)
        assert self.problem.is_dpp()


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
    built: dict[bytes, tuple[_Structure, I64, I64, I64]] = {}
    it = 0
    for it in range(1, max_iter + 1):
        i, j, k = candidate_pairs(prev, r_safe + 2 * math.sqrt(2) * trust_m)
        inner = (k >= 2) & (k <= steps - 2)  # the end knots are fixed
        i, j, k = i[inner], j[inner], k[inner]
        key = np.stack([i, j, k]).tobytes()
        if key not in built:
            built = {key: (_Structure(n, knots, i * knots + k, j * knots + k, start, end, lim), i, j, k)}
        s = built[key][0]
        d = prev[i, k] - prev[j, k]
        s.normals.value = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-9)
        s.centre.value = prev.reshape(-1, 2)
        s.problem.solve(solver=cp.CLARABEL)
        if s.problem.status not in ("optimal", "optimal_inaccurate") or s.p.value is None:
            raise RuntimeError(f"reference SCP: {s.problem.status} at iteration {it}")
        new = np.asarray(s.p.value).reshape(n, knots, 2)
        moved = float(np.max(np.abs(new - prev)))
        prev = new
        if moved < tol:
            break
    return prev, it
