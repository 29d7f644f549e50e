"""The controller's hull model: continuous dynamics, their Jacobians, and inverse dynamics for feedforward.

State [x, y, ψ, u, v, r] ([m; ENU], [rad], body [m/s], [rad/s]); input the body wrench τ = [X, Y, N]
([N], [N], [N·m]). Every function takes a leading axis of any length (the MPC's horizon), so one call
linearises a whole plan.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from wow_proto.vessel import VesselConstants

F64 = npt.NDArray[np.float64]


class ControlModel:
    def __init__(self, vessel: VesselConstants) -> None:
        self.m11 = vessel.mass_kg + vessel.added_mass_surge_kg
        self.m22 = vessel.mass_kg + vessel.added_mass_sway_kg
        self.m33 = vessel.yaw_inertia_kgm2 + vessel.added_inertia_yaw_kgm2
        self.dl, self.dq, self.dr = (
            vessel.linear_damping_nspm,
            vessel.quadratic_damping_ns2pm2,
            vessel.yaw_damping_nms,
        )

    @staticmethod
    def _body_force(psi: F64, force_w: F64 | None) -> tuple[F64, F64]:
        if force_w is None:
            return np.zeros_like(psi), np.zeros_like(psi)
        c, s = np.cos(psi), np.sin(psi)
        return c * force_w[0] + s * force_w[1], -s * force_w[0] + c * force_w[1]

    def f(self, x: F64, tau: F64, force_w: F64 | None = None) -> F64:
        """State derivatives (k, 6) of states x (k, 6) under wrenches τ (k, 3) and an external world-frame
        force [N; ENU] (wind, current), the same at every k."""
        psi, u, v, r = x[:, 2], x[:, 3], x[:, 4], x[:, 5]
        c, s = np.cos(psi), np.sin(psi)
        fbx, fby = self._body_force(psi, force_w)
        out = np.empty_like(x)
        out[:, 0] = c * u - s * v
        out[:, 1] = s * u + c * v
        out[:, 2] = r
        out[:, 3] = (tau[:, 0] + fbx + self.m22 * v * r - self.dl * u - self.dq * np.abs(u) * u) / self.m11
        out[:, 4] = (tau[:, 1] + fby - self.m11 * u * r - self.dl * v - self.dq * np.abs(v) * v) / self.m22
        out[:, 5] = (tau[:, 2] + (self.m11 - self.m22) * u * v - self.dr * r) / self.m33
        return out

    def jacobians(self, x: F64, force_w: F64 | None = None) -> tuple[F64, F64]:
        """∂f/∂x (k, 6, 6) and ∂f/∂τ (k, 6, 3) at states x (k, 6)."""
        k = x.shape[0]
        psi, u, v, r = x[:, 2], x[:, 3], x[:, 4], x[:, 5]
        c, s = np.cos(psi), np.sin(psi)
        a = np.zeros((k, 6, 6))
        if force_w is not None:
            a[:, 3, 2] = (-s * force_w[0] + c * force_w[1]) / self.m11
            a[:, 4, 2] = (-c * force_w[0] - s * force_w[1]) / self.m22
        a[:, 0, 2], a[:, 0, 3], a[:, 0, 4] = -s * u - c * v, c, -s
        a[:, 1, 2], a[:, 1, 3], a[:, 1, 4] = c * u - s * v, s, c
        a[:, 2, 5] = 1.0
        a[:, 3, 3] = (-self.dl - 2 * self.dq * np.abs(u)) / self.m11
        a[:, 3, 4], a[:, 3, 5] = self.m22 * r / self.m11, self.m22 * v / self.m11
        a[:, 4, 3], a[:, 4, 5] = -self.m11 * r / self.m22, -self.m11 * u / self.m22
        a[:, 4, 4] = (-self.dl - 2 * self.dq * np.abs(v)) / self.m22
        a[:, 5, 3] = (self.m11 - self.m22) * v / self.m33
        a[:, 5, 4] = (self.m11 - self.m22) * u / self.m33
        a[:, 5, 5] = -self.dr / self.m33
        b = np.zeros((k, 6, 3))
        b[:, 3, 0], b[:, 4, 1], b[:, 5, 2] = 1 / self.m11, 1 / self.m22, 1 / self.m33
        return a, b

    def inverse(self, nu: F64, nu_dot: F64) -> F64:
        """Wrenches (k, 3) that produce body accelerations nu_dot (k, 3) at body velocities nu (k, 3)."""
        u, v, r = nu[:, 0], nu[:, 1], nu[:, 2]
        out = np.empty_like(nu)
        out[:, 0] = self.m11 * nu_dot[:, 0] - self.m22 * v * r + self.dl * u + self.dq * np.abs(u) * u
        out[:, 1] = self.m22 * nu_dot[:, 1] + self.m11 * u * r + self.dl * v + self.dq * np.abs(v) * v
        out[:, 2] = self.m33 * nu_dot[:, 2] - (self.m11 - self.m22) * u * v + self.dr * r
        return out
