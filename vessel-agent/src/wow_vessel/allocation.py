"""X-drive thrust allocation: four thrusters on the diagonals, body forces and moment ↔ thruster thrusts.

Thrusters, in order front-left, front-right, rear-left, rear-right, push along ±45° in the body frame:
    surge = c·(T1 + T2 + T3 + T4),  sway = s·(T1 − T2 − T3 + T4),  yaw = l·(−T1 + T2 − T3 + T4).
The fourth combination (T1 − T2 + T3 − T4) does nothing, so allocation uses the minimum-norm inverse.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from wow_proto.vessel import VesselConstants

F64 = npt.NDArray[np.float64]


def allocation_matrix(vessel: VesselConstants) -> F64:
    """B (3×4): τ = [X, Y, N] = B·T  [N, N, N·m] from thrusts T [N]."""
    c, s = np.cos(vessel.thruster_angle_rad), np.sin(vessel.thruster_angle_rad)
    lever = vessel.thruster_lever_m
    return np.array([[c, c, c, c], [s, -s, -s, s], [-lever, lever, -lever, lever]])


def allocate(tau: F64, b_pinv: F64, t_max_n: float) -> F64:
    """Minimum-norm thrusts for τ, scaled down together when any thruster would saturate (keeps direction)."""
    thrust = b_pinv @ tau
    peak = max(map(abs, thrust.tolist()))
    return thrust * (t_max_n / peak) if peak > t_max_n else thrust
