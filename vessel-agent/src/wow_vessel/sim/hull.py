"""3-DOF (surge, sway, yaw) hull dynamics after Fossen: rigid body plus added mass, Coriolis, linear plus
quadratic damping on the velocity relative to the water, first-order thruster lag and saturation.

State s = [x, y, ψ, u, v, r, T1..T4]: position [m; ENU], heading [rad; CCW from east], body velocities
[m/s, m/s, rad/s], actual thrusts [N].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from wow_proto.vessel import VesselConstants

from wow_vessel.allocation import allocation_matrix

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Loads:
    """What the environment does to the hull at one instant, in the world frame."""

    water_velocity_mps: F64
    """Current plus wave orbital velocity at the hull [m/s; ENU]."""
    external_force_n: F64
    """Wave (Froude–Krylov + added mass) and wind forces [N; ENU]."""


class Hull:
    def __init__(self, vessel: VesselConstants) -> None:
        self.v = vessel
        self.m11 = vessel.mass_kg + vessel.added_mass_surge_kg
        self.m22 = vessel.mass_kg + vessel.added_mass_sway_kg
        self.m33 = vessel.yaw_inertia_kgm2 + vessel.added_inertia_yaw_kgm2
        self.b = allocation_matrix(vessel)
        self._b_rows = self.b.tolist()

    def derivative(self, s: F64, cmd_n: F64, loads: Loads) -> F64:
        """ds/dt for one hull (10,) or a fleet (n, 10), with commands (…, 4) and loads (…, 2)."""
        if s.ndim == 1 or len(s) == 1:
            one = self._derivative_one(s.reshape(-1), cmd_n.reshape(-1), loads)
            return one if s.ndim == 1 else one[None, :]
        return self.fleet_derivative(s, cmd_n, loads)

    def _derivative_one(self, s: F64, cmd_n: F64, loads: Loads) -> F64:
        """`derivative` for one hull in Python floats: a SITL boat steps a fleet of one 500 times a second,
        and on ten-element arrays numpy's per-call cost is most of the work."""
        _, _, psi, u, v, r, t1, t2, t3, t4 = s.tolist()
        k1, k2, k3, k4 = cmd_n.tolist()
        wx, wy = np.asarray(loads.water_velocity_mps).reshape(-1).tolist()
        fx, fy = np.asarray(loads.external_force_n).reshape(-1).tolist()
        c, sn = math.cos(psi), math.sin(psi)
        ur, vr = u - (c * wx + sn * wy), v - (-sn * wx + c * wy)
        fbx, fby = c * fx + sn * fy, -sn * fx + c * fy
        (a1, a2, a3, a4), (b1, b2, b3, b4), (n1, n2, n3, n4) = self._b_rows
        tx = a1 * t1 + a2 * t2 + a3 * t3 + a4 * t4
        ty = b1 * t1 + b2 * t2 + b3 * t3 + b4 * t4
        tn = n1 * t1 + n2 * t2 + n3 * t3 + n4 * t4
        dl, dq, lag = self.v.linear_damping_nspm, self.v.quadratic_damping_ns2pm2, self.v.thruster_lag_s
        hi = self.v.thruster_max_n
        lo = -hi
        return np.array(
            [
                c * u - sn * v,
                sn * u + c * v,
                r,
                (tx + fbx + self.m22 * v * r - dl * ur - dq * abs(ur) * ur) / self.m11,
                (ty + fby - self.m11 * u * r - dl * vr - dq * abs(vr) * vr) / self.m22,
                (tn + (self.m11 - self.m22) * u * v - self.v.yaw_damping_nms * r) / self.m33,
                (min(max(k1, lo), hi) - t1) / lag,
                (min(max(k2, lo), hi) - t2) / lag,
                (min(max(k3, lo), hi) - t3) / lag,
                (min(max(k4, lo), hi) - t4) / lag,
            ]
        )

    def fleet_derivative(self, s: F64, cmd_n: F64, loads: Loads) -> F64:
        """`derivative` as arrays, for any number of hulls (a fleet's, or one hull's as (10,))."""
        single = s.ndim == 1
        s2, cmd = np.atleast_2d(s), np.atleast_2d(cmd_n)
        water, force = np.atleast_2d(loads.water_velocity_mps), np.atleast_2d(loads.external_force_n)
        psi, u, v, r = s2[:, 2], s2[:, 3], s2[:, 4], s2[:, 5]
        thrust = s2[:, 6:10]
        c, sn = np.cos(psi), np.sin(psi)
        # Water velocity and external force into the body frame.
        uc, vc = c * water[:, 0] + sn * water[:, 1], -sn * water[:, 0] + c * water[:, 1]
        fbx, fby = c * force[:, 0] + sn * force[:, 1], -sn * force[:, 0] + c * force[:, 1]
        ur, vr = u - uc, v - vc
        dl, dq = self.v.linear_damping_nspm, self.v.quadratic_damping_ns2pm2
        tau = thrust @ self.b.T
        out = np.empty_like(s2)
        out[:, 0] = c * u - sn * v
        out[:, 1] = sn * u + c * v
        out[:, 2] = r
        out[:, 3] = (tau[:, 0] + fbx + self.m22 * v * r - dl * ur - dq * np.abs(ur) * ur) / self.m11
        out[:, 4] = (tau[:, 1] + fby - self.m11 * u * r - dl * vr - dq * np.abs(vr) * vr) / self.m22
        out[:, 5] = (tau[:, 2] + (self.m11 - self.m22) * u * v - self.v.yaw_damping_nms * r) / self.m33
        limit = self.v.thruster_max_n
        out[:, 6:10] = (np.minimum(np.maximum(cmd, -limit), limit) - thrust) / self.v.thruster_lag_s
        return out[0] if single else out

    def step(self, s: F64, cmd_n: F64, loads: Loads, dt_s: float) -> F64:
        """One RK4 step with the loads held over the step."""
        k1 = self.derivative(s, cmd_n, loads)
        k2 = self.derivative(s + dt_s / 2 * k1, cmd_n, loads)
        k3 = self.derivative(s + dt_s / 2 * k2, cmd_n, loads)
        k4 = self.derivative(s + dt_s * k3, cmd_n, loads)
        return np.asarray(s + dt_s / 6 * (k1 + 2 * k2 + 2 * k3 + k4), dtype=np.float64)


def initial_state(x_m: float = 0.0, y_m: float = 0.0, heading_rad: float = 0.0) -> F64:
    return np.array([x_m, y_m, heading_rad, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
