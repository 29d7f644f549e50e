"""The fleet QP: one block per vessel, built once, then updated in place every SCP iteration.

Variables per vessel: x[0..K], y[0..K] (knot positions [m]) and one slack per knot [m].
Rows per vessel, in order: position bounds (trust region, or equality at the fixed boundary knots), slack ≥ 0,
velocity octagon per interval, acceleration octagon per inner knot, and collision slots (two rows per slot:
the same hyperplane at both ends of an interval, so the straight chord between knots is separated too).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import osqp
import scipy.sparse as sp

from wow_planner.motion.scp.config import ScpConfig

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
_DIRS = np.array([[math.cos(a), math.sin(a)] for a in np.arange(4) * math.pi / 4])
_INSCRIBED = math.cos(math.pi / 8)
"""An octagon with face distance b·cos(π/8) fits inside the circle of radius b."""


@dataclass(frozen=True)
class Layout:
    """Where each variable and row of one vessel's block lives."""

    k: int
    slots: int

    @property
    def n_var(self) -> int:
        return 3 * (self.k + 1)

    def x(self, knot: int | I64) -> int | I64:
        return knot

    def y(self, knot: int | I64) -> int | I64:
        return knot + self.k + 1

    def s(self, knot: int | I64) -> int | I64:
        return knot + 2 * (self.k + 1)

    @property
    def row_pos(self) -> int:
        return 0

    @property
    def row_slack(self) -> int:
        return 2 * (self.k + 1)

    @property
    def row_vel(self) -> int:
        return 3 * (self.k + 1)

    @property
    def row_acc(self) -> int:
        return self.row_vel + 4 * self.k

    @property
    def row_slot(self) -> int:
        return self.row_acc + 4 * (self.k - 1)

    @property
    def n_row(self) -> int:
        return self.row_slot + 2 * self.k * self.slots


def _template(lay: Layout) -> tuple[sp.coo_matrix, I64]:
    """One vessel's constraint matrix, and for each slot row the triplet indices of its x, y, s entries."""
    rows: list[int] = []
    cols: list[int] = []
    vals: list[float] = []

    def put(r: int, c: int, v: float) -> None:
        rows.append(r)
        cols.append(c)
        vals.append(v)

    for i in range(2 * (lay.k + 1)):
        put(lay.row_pos + i, i, 1.0)
    for i in range(lay.k + 1):
        put(lay.row_slack + i, int(lay.s(i)), 1.0)
    for k in range(lay.k):
        for m, (cx, cy) in enumerate(_DIRS):
            r = lay.row_vel + 4 * k + m
            for knot, sign in ((k, -1.0), (k + 1, 1.0)):
                _put_dir(put, lay, r, knot, sign, cx, cy)
    for k in range(1, lay.k):
        for m, (cx, cy) in enumerate(_DIRS):
            r = lay.row_acc + 4 * (k - 1) + m
            for knot, w in ((k - 1, 1.0), (k, -2.0), (k + 1, 1.0)):
                _put_dir(put, lay, r, knot, w, cx, cy)
    slot_entries = np.empty((lay.k, lay.slots, 2, 3), dtype=np.int64)
    for k in range(lay.k):
        for m in range(lay.slots):
            for end in (0, 1):
                r = lay.row_slot + (k * lay.slots + m) * 2 + end
                knot = k + end
                for c, col in enumerate((lay.x(knot), lay.y(knot), lay.s(knot))):
                    slot_entries[k, m, end, c] = len(vals)
                    put(r, int(col), 1.0)  # placeholder; real coefficients arrive with each update
    coo = sp.coo_matrix((vals, (rows, cols)), shape=(lay.n_row, lay.n_var))
    return coo, slot_entries


def _put_dir(put: object, lay: Layout, r: int, knot: int, w: float, cx: float, cy: float) -> None:
    if abs(cx) > 1e-12:
        put(r, int(lay.x(knot)), w * cx)  # type: ignore[operator]
    if abs(cy) > 1e-12:
        put(r, int(lay.y(knot)), w * cy)  # type: ignore[operator]


def _cost(lay: Layout, dt: float, prox: float, slack_weight: float) -> sp.csc_matrix:
    """½ xᵀPx: Σ ‖a_k‖²·dt (control effort, a_k the second difference over dt²), a proximal pull towards the
    previous iterate (it keeps P positive definite, which ADMM needs to converge quickly) and a stiff
    quadratic on the slacks. A linear (exact) slack penalty would dominate ‖q‖ and with it ADMM's relative
    dual tolerance, so solves would stop before the effort had moved at all."""
    k = lay.k
    d2 = sp.diags([1.0, -2.0, 1.0], [0, 1, 2], shape=(k - 1, k + 1))
    block = (d2.T @ d2) * (2.0 / dt**3) + sp.identity(k + 1) * prox
    slack = sp.identity(k + 1) * slack_weight
    return sp.block_diag([block, block, slack]).tocsc()


class FleetQp:
    """Every vessel's QP, all of one shape: matrices are built once per vessel and only updated.

    The blocks are independent (the hyperplanes split each pair's clearance between its two vessels), so
    each vessel has its own OSQP instance: each adapts its own ADMM step size and stops when its own block
    has converged, instead of the whole fleet waiting for the slowest block.
    """

    def __init__(self, n_vessels: int, cfg: ScpConfig, dt_s: float) -> None:
        self.n = n_vessels
        self.cfg = cfg
        self.dt = dt_s
        self.lay = Layout(cfg.steps, cfg.slots)
        coo, slot_entries = _template(self.lay)
        self._a_v = coo.tocsc()
        self._slot_data_idx = self._data_index(coo, self._a_v, slot_entries)
        self._p_v = _cost(self.lay, dt_s, cfg.prox_weight, cfg.slack_penalty)
        self._p_v_upper = sp.triu(self._p_v, format="csc")
        self._q_v = np.zeros(self.lay.n_var)
        self._pos_mask = np.arange(self.lay.n_var) < 2 * (self.lay.k + 1)
        self.a_data = np.tile(self._a_v.data, (n_vessels, 1))
        self.l = np.full((n_vessels, self.lay.n_row), -np.inf)
        self.u = np.full((n_vessels, self.lay.n_row), np.inf)
        self._static_bounds()
        self._y = np.zeros((n_vessels, self.lay.n_row))
        self.solvers = [self._setup_one(v) for v in range(n_vessels)]
        self.admm_iterations = 0

    def _setup_one(self, v: int) -> osqp.OSQP:
        solver = osqp.OSQP()
        a = self._a_v.copy()
        solver.setup(
            self._p_v_upper,
            self._q_v,
            a,
            self.l[v],
            self.u[v],
            verbose=False,
            warm_starting=True,
            polishing=False,
            eps_abs=self.cfg.eps,
            eps_rel=self.cfg.eps,
            max_iter=4000,
            adaptive_rho=True,
            check_termination=10,
        )
        return solver

    @staticmethod
    def _data_index(coo: sp.coo_matrix, csc: sp.csc_matrix, entries: I64) -> I64:
        """Map triplet positions to positions in the CSC data array (entries are unique)."""
        marker = sp.coo_matrix(
            (np.arange(1, coo.nnz + 1, dtype=np.float64), (coo.row, coo.col)), shape=coo.shape
        )
        marker_csc = marker.tocsc()
        where = np.empty(coo.nnz, dtype=np.int64)
        where[marker_csc.data.astype(np.int64) - 1] = np.arange(coo.nnz)
        assert np.array_equal(marker_csc.indices, csc.indices)
        return where[entries]

    def _static_bounds(self) -> None:
        self.l[:, self.lay.row_slack : self.lay.row_vel] = 0.0
        self.set_dynamic_limits(self.cfg.v_max_mps, self.cfg.a_max_mps2)

    def set_dynamic_limits(self, v_max_mps: float, a_max_mps2: float) -> None:
        """Speed and acceleration limits of the knots (inscribed octagons)."""
        lay = self.lay
        bv = v_max_mps * _INSCRIBED * self.dt
        self.l[:, lay.row_vel : lay.row_acc], self.u[:, lay.row_vel : lay.row_acc] = -bv, bv
        ba = a_max_mps2 * _INSCRIBED * self.dt**2
        self.l[:, lay.row_acc : lay.row_slot], self.u[:, lay.row_acc : lay.row_slot] = -ba, ba

    def set_positions(self, lower: F64, upper: F64) -> None:
        """Bounds on knot positions, shape (N, K+1, 2) each (equal at fixed knots)."""
        end = 2 * (self.lay.k + 1)
        self.l[:, :end] = np.concatenate([lower[..., 0], lower[..., 1]], axis=1)
        self.u[:, :end] = np.concatenate([upper[..., 0], upper[..., 1]], axis=1)

    def set_slots(self, normal: F64, rhs: F64, active: npt.NDArray[np.bool_]) -> None:
        """Collision slots: normal (N, K, S, 2), rhs (N, K, S, 2): nᵀp + s ≥ rhs; unused slots are free."""
        lay = self.lay
        coef = np.empty((self.n, lay.k, lay.slots, 2, 3))
        coef[..., 0] = normal[..., None, 0]
        coef[..., 1] = normal[..., None, 1]
        coef[..., 2] = 1.0
        coef[~active] = 0.0
        coef[~active, :, 2] = 1.0
        self.a_data[:, self._slot_data_idx.ravel()] = coef.reshape(self.n, -1)
        self.l[:, lay.row_slot :] = np.where(active[..., None], rhs, -np.inf).reshape(self.n, -1)

    def solve(self, prev: F64) -> tuple[F64, F64, str]:
        """Solve every vessel for its step δ = p − prev; returns positions (N, K+1, 2), slacks and a status.

        Working in δ keeps the numbers small: in absolute positions the objective is dominated by the
        constant ½w‖prev‖², and ADMM's relative tolerance would then swamp the control effort.
        """
        k1 = self.lay.k + 1
        x_prev = np.zeros((self.n, self.lay.n_var))
        x_prev[:, :k1], x_prev[:, k1 : 2 * k1] = prev[..., 0], prev[..., 1]
        out = x_prev.copy()
        worst = "solved"
        a = self._a_v.copy()
        for v, solver in enumerate(self.solvers):
            a.data = self.a_data[v]
            shift = a @ x_prev[v]
            q = self._q_v + self._p_v @ x_prev[v] - self.cfg.prox_weight * x_prev[v] * self._pos_mask
            solver.update(q=q, Ax=self.a_data[v], l=self.l[v] - shift, u=self.u[v] - shift)
            solver.warm_start(x=np.zeros(self.lay.n_var), y=self._y[v])
            res = solver.solve(raise_error=False)
            self.admm_iterations += int(res.info.iter)
            status = str(res.info.status)
            if status.startswith("solved") and np.all(np.isfinite(res.x)):
                out[v] = x_prev[v] + res.x
                self._y[v] = res.y
            else:
                worst = status
        pos = np.stack([out[:, :k1], out[:, k1 : 2 * k1]], axis=-1)
        return pos, out[:, 2 * k1 :], worst
