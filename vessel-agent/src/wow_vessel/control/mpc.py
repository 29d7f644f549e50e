"""MPC on OSQP: J = Σ (x−x_r)ᵀQ(x−x_r) + (τ−τ_r)ᵀR(τ−τ_r), linearised about the reference every tick.

The sparse QP is built once in the constructor; each tick updates only the dynamics values, the cost vector
and the bounds, then solves warm-started. Thruster limits enter exactly: the thrusts B⁺τ of the minimum-norm
X-drive allocation are bounded rows of the QP. When the solver fails, the previous command is kept (clamped)
and the failure is reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import osqp
import scipy.sparse as sp
from wow_proto.vessel import VesselConstants

from wow_vessel.allocation import allocate, allocation_matrix
from wow_vessel.control.model import ControlModel

F64 = npt.NDArray[np.float64]
NS, NU = 6, 3
NX = NS + NU
"""The plan's state: the hull's six, plus the wrench the lagging thrusters actually deliver."""


@dataclass(frozen=True)
class MpcConfig:
    horizon: int = 12
    """Steps N [1]."""
    dt_s: float = 0.1
    """Step [s] (10 Hz)."""
    q: tuple[float, ...] = (60.0, 60.0, 400.0, 5.0, 5.0, 20.0, 0.0, 0.0, 0.0)
    """State weights [x, y, ψ, u, v, r, X, Y, N]: heading weighs most, so the jets stay parallel."""
    r: tuple[float, ...] = (0.002, 0.002, 0.02)
    """Input weights on the deviation from the feedforward wrench."""
    terminal_factor: float = 5.0
    thrust_margin: float = 0.95
    """Fraction of the thrusters' rating the plan may use [1]."""


@dataclass(frozen=True)
class MpcResult:
    thrust_n: F64
    """Thruster commands, front-left, front-right, rear-left, rear-right [N]."""
    wrench: F64
    ok: bool
    status: str
    iterations: int


class Mpc:
    def __init__(self, vessel: VesselConstants, cfg: MpcConfig | None = None) -> None:
        self.cfg = cfg or MpcConfig()
        self.model = ControlModel(vessel)
        self.b_alloc = allocation_matrix(vessel)
        self.b_pinv: F64 = np.asarray(np.linalg.pinv(self.b_alloc), dtype=np.float64)
        self.t_max = vessel.thruster_max_n
        n = self.cfg.horizon
        self.n_x, self.n_u = NX * (n + 1), NU * n
        self._build()
        self.last_thrust = np.zeros(4)
        self.lag_s = vessel.thruster_lag_s
        self.delivered = np.zeros(NU)
        self._eye = np.eye(NX)
        self._lag_a = -np.eye(NU) / self.lag_s
        self._lag_b = np.zeros((NX, NU))
        self._lag_b[NS:] = np.eye(NU) / self.lag_s
        """The wrench the thrusters deliver now, tracked from the commands sent [N, N, N·m]."""

    # ---- construction ------------------------------------------------------------------------------
    def _build(self) -> None:
        n, cfg = self.cfg.horizon, self.cfg
        q = np.diag(cfg.q)
        p = sp.block_diag([*([q] * n), q * cfg.terminal_factor, *([np.diag(cfg.r)] * n)], format="csc")
        # Dynamics rows: −x_{k+1} + A_k x_k + B_k u_k = −c_k, with A and B dense so their pattern is fixed.
        rows, cols, vals = [], [], []
        for k in range(n + 1):
            for i in range(NX):
                rows.append(k * NX + i)
                cols.append(k * NX + i)
                vals.append(-1.0)
        for k in range(n):
            for i in range(NX):
                for j in range(NX):
                    rows.append((k + 1) * NX + i)
                    cols.append(k * NX + j)
                    vals.append(1.0)
                for j in range(NU):
                    rows.append((k + 1) * NX + i)
                    cols.append(self.n_x + k * NU + j)
                    vals.append(1.0)
        n_dyn = NX * (n + 1)
        # Thrust rows: B⁺ u_k within ±T_max.
        for k in range(n):
            for t in range(4):
                for j in range(NU):
                    rows.append(n_dyn + k * 4 + t)
                    cols.append(self.n_x + k * NU + j)
                    vals.append(float(self.b_pinv[t, j]) or 1e-12)
        shape = (n_dyn + 4 * n, self.n_x + self.n_u)
        coo = sp.coo_matrix((vals, (rows, cols)), shape=shape)
        self._a = coo.tocsc()
        self._locate(coo)
        self.l = np.zeros(shape[0])
        self.u = np.zeros(shape[0])
        t_lim = self.t_max * cfg.thrust_margin
        self.l[n_dyn:], self.u[n_dyn:] = -t_lim, t_lim
        self.q_vec = np.zeros(shape[1])
        self.solver = osqp.OSQP()
        self.solver.setup(
            sp.triu(p, format="csc"),
            self.q_vec,
            self._a,
            self.l,
            self.u,
            verbose=False,
            warm_starting=True,
            polishing=False,
            eps_abs=1e-4,
            eps_rel=1e-4,
            max_iter=400,
            check_termination=10,
            adaptive_rho=True,
        )
        self._p_diag = p.diagonal()

    def _locate(self, coo: sp.coo_matrix) -> None:
        """Where each A_k / B_k entry lives in the CSC data array (so updates are one fancy assignment)."""
        n = self.cfg.horizon
        marker = sp.coo_matrix(
            (np.arange(1, coo.nnz + 1, dtype=np.float64), (coo.row, coo.col)), shape=coo.shape
        )
        order = marker.tocsc().data.astype(np.int64) - 1
        where = np.empty(coo.nnz, dtype=np.int64)
        where[order] = np.arange(coo.nnz)
        first = NX * (n + 1)
        per_step = NX * (NX + NU)
        idx = np.arange(first, first + n * per_step).reshape(n, NX, NX + NU)
        self._ab_idx = where[idx]

    # ---- per tick ----------------------------------------------------------------------------------
    def augment(self, x0: F64, x_ref: F64, tau_ref: F64) -> tuple[F64, F64]:
        """The plan's state and reference: the hull's six plus the delivered wrench (the lag's state)."""
        x0 = np.concatenate([x0, self.delivered])
        x_ref = np.concatenate([x_ref, np.vstack([tau_ref, tau_ref[-1:]])], axis=1)
        return x0, x_ref

    def solve(self, x0: F64, x_ref: F64, tau_ref: F64, force_w: F64 | None = None) -> MpcResult:
        """x0 (6,), x_ref (N+1, 6) with heading unwrapped near x0, tau_ref (N, 3) feedforward, and the
        estimated external force [N; ENU], held over the horizon (offset-free tracking)."""
        x0, x_ref = self.augment(x0, x_ref, tau_ref)
        result = self._solve(x0, x_ref, tau_ref, force_w)
        # The thrusters lag: what they deliver over the next tick relaxes towards the command.
        decay = math.exp(-self.cfg.dt_s / self.lag_s)
        self.delivered = result.wrench + (self.delivered - result.wrench) * decay
        return result

    def linearise(self, x_ref: F64, tau_ref: F64, force_w: F64 | None) -> tuple[F64, F64, F64]:
        """The plan's dynamics about the reference, x_{k+1} = A_k x_k + B_k u_k + c_k: (A (N, 9, 9),
        B (N, 9, 3), c (N, 9)), with the augmented reference x_ref (N+1, 9)."""
        n, dt = self.cfg.horizon, self.cfg.dt_s
        xs, taus = x_ref[:n, :NS], x_ref[:n, NS:]
        a_c, b_c = self.model.jacobians(xs, force_w)
        a9 = np.zeros((n, NX, NX))
        a9[:, :NS, :NS], a9[:, :NS, NS:] = a_c, b_c
        a9[:, NS:, NS:] = self._lag_a
        # Second-order hold of the linearisation: Euler's error over a 0.1 s step shows up as a bias.
        a_dt = a9 * dt
        a_d = self._eye + a_dt + a_dt @ a_dt / 2
        b_d = (self._eye + a_dt / 2) @ self._lag_b * dt
        f = np.zeros((n, NX))
        f[:, :NS] = self.model.f(xs, taus, force_w)
        c = (
            x_ref[:n]
            + f * dt
            - np.einsum("kij,kj->ki", a_d, x_ref[:n])
            - np.einsum("kij,kj->ki", b_d, tau_ref)
        )
        return a_d, b_d, c

    def _solve(self, x0: F64, x_ref: F64, tau_ref: F64, force_w: F64 | None) -> MpcResult:
        n = self.cfg.horizon
        data = self._a.data
        a_d, b_d, c = self.linearise(x_ref, tau_ref, force_w)
        data[self._ab_idx] = np.concatenate([a_d, b_d], axis=2)
        self.l[:NX] = self.u[:NX] = -x0
        self.l[NX : NX * (n + 1)] = self.u[NX : NX * (n + 1)] = -c.ravel()
        self.q_vec[: self.n_x] = -self._p_diag[: self.n_x] * x_ref.ravel()
        self.q_vec[self.n_x :] = -self._p_diag[self.n_x :] * tau_ref.ravel()
        self.solver.update(q=self.q_vec, Ax=data, l=self.l, u=self.u)
        res = self.solver.solve(raise_error=False)
        status = str(res.info.status)
        if status != "solved" or res.x is None or not np.all(np.isfinite(res.x)):
            held = np.clip(self.last_thrust, -self.t_max, self.t_max)
            return MpcResult(held, self.b_alloc @ held, False, status, int(res.info.iter))
        wrench = np.asarray(res.x[self.n_x : self.n_x + NU], dtype=np.float64)
        thrust = allocate(wrench, self.b_pinv, self.t_max)
        self.last_thrust = thrust
        return MpcResult(thrust, wrench, True, status, int(res.info.iter))


def unwrap_near(angles: F64, reference: float) -> F64:
    """Shift a continuous heading sequence (horizon_reference unwraps it) by whole turns so that its first
    value is within π of `reference`."""
    shift = 2 * math.pi * round((reference - float(angles[0])) / (2 * math.pi))
    return angles + shift
