"""Feasibility limits of a fleet, derived from its project config and the reference vessel."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from wow_proto.project import FleetConfig
from wow_proto.vessel import VesselConstants

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Limits:
    max_speed_mps: float
    """[m/s]"""
    max_accel_mps2: float
    """[m/s²]"""
    max_yaw_rate_radps: float
    """[rad/s]"""
    separation_m: float
    """Hull diameter plus buffer, centre to centre [m]."""
    area_m: F64
    """Show-area polygon vertices [m; local ENU], shape (V, 2)."""
    area_margin_m: float
    """Vessels keep at least this far inside the polygon [m]."""
    vessel: VesselConstants | None = None
    """When set, acceleration is checked as thrust: m·a plus drag must fit the X-drive in that direction."""


def limits_for(fleet: FleetConfig) -> Limits:
    """Planning acceleration: the X-drive's weakest-direction thrust less drag at half the speed limit, over
    mass plus added mass, unless the project sets one. Validation checks thrust exactly (see validate)."""
    lim = fleet.limits
    accel = lim.max_accel_mps2 or fleet.vessel.max_accel_mps2(lim.max_speed_mps / 2)
    return Limits(
        max_speed_mps=lim.max_speed_mps,
        max_accel_mps2=accel,
        max_yaw_rate_radps=lim.max_yaw_rate_radps,
        separation_m=fleet.separation_m,
        area_m=np.asarray(fleet.area.as_xy(), dtype=np.float64),
        area_margin_m=lim.area_margin_m,
        vessel=fleet.vessel,
    )
