"""The controller's hull model: continuous dynamics, their Jacobians, and inverse dynamics for feedforward.

State [x, y, ψ, u, v, r] ([m; ENU], [rad], body [m/s], [rad/s]); input the body wrench τ = [X, Y, N]
([N], [N], [N·m]).
"""

from __future__ import annotations

import math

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

    def f(self, x: F64, tau: F64, force_w: F64 | None = None) -> F64:
        """State derivative under wrench τ and an external world-frame force [N; ENU] (wind, current)."""
        psi, u, v, r = x[2:6]
        c, s = math.cos(psi), math.sin(psi)
        fx, fy = (0.0, 0.0) if force_w is None else (float(force_w[0]), float(force_w[1]))
        fbx, fby = c * fx + s * fy, -s * fx + c * fy
        return np.array(
            [
                c * u - s * v,
                s * u + c * v,
                r,
                (tau[0] + fbx + self.m22 * v * r - self.dl * u - self.dq * abs(u) * u) / self.m11,
                (tau[1] + fby - self.m11 * u * r - self.dl * v - self.dq * abs(v) * v) / self.m22,
                (tau[2] + (self.m11 - self.m22) * u * v - self.dr * r) / self.m33,
            ]
        )

    def jacobians(self, x: F64, force_w: F64 | None = None) -> tuple[F64, F64]:
        """∂f/∂x (6×6) and ∂f/∂τ (6×3) at x."""
        psi, u, v, r = x[2:6]
        c, s = math.cos(psi), math.sin(psi)
        a = np.zeros((6, 6))
        if force_w is not None:
            fx, fy = float(force_w[0]), float(force_w[1])
            a[3, 2] = (-s * fx + c * fy) / self.m11
            a[4, 2] = (-c * fx - s * fy) / self.m22
        a[0, 2], a[0, 3], a[0, 4] = -s * u - c * v, c, -s
        a[1, 2], a[1, 3], a[1, 4] = c * u - s * v, s, c
        a[2, 5] = 1.0
        a[3, 3] = (-self.dl - 2 * self.dq * abs(u)) / self.m11
        a[3, 4], a[3, 5] = self.m22 * r / self.m11, self.m22 * v / self.m11
        a[4, 3], a[4, 5] = -self.m11 * r / self.m22, -self.m11 * u / self.m22
        a[4, 4] = (-self.dl - 2 * self.dq * abs(v)) / self.m22
        a[5, 3], a[5, 4] = (self.m11 - self.m22) * v / self.m33, (self.m11 - self.m22) * u / self.m33
        a[5, 5] = -self.dr / self.m33
        b = np.zeros((6, 3))
        b[3, 0], b[4, 1], b[5, 2] = 1 / self.m11, 1 / self.m22, 1 / self.m33
        return a, b

    def body_force_to_world(self, psi: float, force_b: F64) -> F64:
        c, s = math.cos(psi), math.sin(psi)
        return np.array([c * force_b[0] - s * force_b[1], s * force_b[0] + c * force_b[1]])

    def inverse(self, nu: F64, nu_dot: F64) -> F64:
        """The wrench that produces body acceleration nu_dot at body velocity nu (feedforward)."""
        u, v, r = nu
        return np.array(
            [
                self.m11 * nu_dot[0] - self.m22 * v * r + self.dl * u + self.dq * abs(u) * u,
                self.m22 * nu_dot[1] + self.m11 * u * r + self.dl * v + self.dq * abs(v) * v,
                self.m33 * nu_dot[2] - (self.m11 - self.m22) * u * v + self.dr * r,
            ]
        )
