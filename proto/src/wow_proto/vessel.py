"""Reference vessel constants, shared by the planner's feasibility checks and the vessel simulator.

The vessel is a round holonomic hull with four thrusters in an X at 45°. Values are those of the reference
boat; a fleet may override them in its project.
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
import numpy.typing as npt
from pydantic import Field

from wow_proto.base import WowModel

MAX_FLEET = 2000
"""The most vessels a project may have (Project's vessel_count): every fleet-sized list is capped here [1]."""
MAX_MASS_KG = 1.0e4
"""Upper bound on a hull's masses [kg] and inertias [kg·m²]: ten tonnes is no show boat."""
MAX_FORCE_N = 1.0e5
"""Upper bound on a thruster's force [N] and on the damping coefficients [N per unit of speed]."""

Mass = Annotated[float, Field(gt=0, le=MAX_MASS_KG)]
"""A rigid-body mass [kg] or inertia [kg·m²]: never zero."""
AddedMass = Annotated[float, Field(ge=0, le=MAX_MASS_KG)]
"""Water moved with the hull [kg] or [kg·m²]: may be neglected."""
Damping = Annotated[float, Field(ge=0, le=MAX_FORCE_N)]
"""A damping coefficient [N per unit of speed]: may be neglected."""


class VesselConstants(WowModel):
    hull_diameter_m: float = Field(default=0.5, gt=0, le=5, description="Hull diameter [m]")
    mass_kg: Mass = Field(default=20.0, description="Rigid-body mass [kg]")
    added_mass_surge_kg: AddedMass = Field(default=5.0, description="Added mass in surge [kg]")
    added_mass_sway_kg: AddedMass = Field(default=5.0, description="Added mass in sway [kg]")
    yaw_inertia_kgm2: Mass = Field(default=1.2, description="Yaw moment of inertia [kg·m²]")
    added_inertia_yaw_kgm2: AddedMass = Field(default=0.0, description="Added yaw inertia [kg·m²]")
    thruster_angle_rad: float = Field(
        default=math.pi / 4,
        gt=0,
        lt=math.pi / 2,
        description="Thruster mounting angle from the surge axis [rad]; at 0 or 90° the X-drive cannot push "
        "sideways or ahead",
    )
    thruster_lever_m: float = Field(
        default=0.30, gt=0, le=5, description="Thruster lever arm about the yaw axis [m]"
    )
    thruster_max_n: float = Field(
        default=20.0, gt=0, le=MAX_FORCE_N, description="Maximum thrust per thruster [N]"
    )
    thruster_lag_s: float = Field(
        default=0.1, gt=0, le=10, description="First-order thruster time constant [s]"
    )
    linear_damping_nspm: Damping = Field(default=10.0, description="Linear damping surge/sway [N·s/m]")
    quadratic_damping_ns2pm2: Damping = Field(
        default=60.0, description="Quadratic damping surge/sway [N·s²/m²]"
    )
    yaw_damping_nms: Damping = Field(default=2.0, description="Linear yaw damping [N·m·s]")
    max_speed_mps: float = Field(default=0.8, gt=0, le=20, description="Maximum operational speed [m/s]")
    displaced_volume_m3: float = Field(default=0.02, gt=0, le=100, description="Displaced volume ∇ [m³]")
    wind_area_m2: float = Field(default=0.15, gt=0, le=100, description="Frontal wind area [m²]")
    wind_drag_coeff: float = Field(default=1.0, gt=0, le=10, description="Wind drag coefficient C_d [1]")

    def max_planar_force_n(self) -> float:
        """Largest force the X-drive can push in its weakest direction [N].

        Along a diagonal only two thrusters contribute fully; along the surge axis all four contribute at
        cos 45°. The weakest direction bounds what a planner may ask for in any direction.
        """
        c, s = math.cos(self.thruster_angle_rad), math.sin(self.thruster_angle_rad)
        axis = 4.0 * self.thruster_max_n * min(c, s)
        diagonal = 2.0 * self.thruster_max_n * (c + s) / math.sqrt(2.0)
        return min(axis, diagonal)

    def force_capacity_n(self, body_angle_rad: float | npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Largest pure-translation force the X-drive makes in a body-frame direction [N]."""
        phi = np.asarray(body_angle_rad, dtype=np.float64)
        return self.force_capacity_along_n(np.cos(phi), np.sin(phi))

    def force_capacity_along_n(
        self, forward: npt.NDArray[np.float64], left: npt.NDArray[np.float64]
    ) -> npt.NDArray[np.float64]:
        """force_capacity_n for a body-frame unit direction (forward, left) [N]; zero for a zero vector.

        Each thruster pushes either way along its axis; the best sign pattern gives T·Σ|cos(φ − αᵢ)| over the
        four thrusters (two on each diagonal), with no net yaw moment by symmetry. With cos(φ ∓ a) =
        u·cos a ± v·sin a and |p + q| + |p − q| = 2·max(|p|, |q|), that is 4T·max(|u·cos a|, |v·sin a|): no
        trigonometry per sample.
        """
        a = self.thruster_angle_rad
        along = np.abs(np.asarray(forward, dtype=np.float64) * math.cos(a))
        across = np.abs(np.asarray(left, dtype=np.float64) * math.sin(a))
        return np.asarray(4.0 * self.thruster_max_n * np.maximum(along, across), dtype=np.float64)

    def speed_every_heading_mps(self) -> float:
        """Fastest steady speed the hull holds in every heading: drag c_l·v + c_q·v² equals the X-drive's
        weakest-direction force (along a diagonal for the reference hull) [m/s]."""
        f, c_l, c_q = self.max_planar_force_n(), self.linear_damping_nspm, self.quadratic_damping_ns2pm2
        if c_q == 0:
            return f / c_l if c_l > 0 else math.inf
        return (-c_l + math.sqrt(c_l * c_l + 4 * c_q * f)) / (2 * c_q)

    @property
    def effective_mass_kg(self) -> float:
        """Rigid-body mass plus the larger added mass [kg]."""
        return self.mass_kg + max(self.added_mass_surge_kg, self.added_mass_sway_kg)

    def max_accel_mps2(self, speed_mps: float | None = None) -> float:
        """Acceleration the hull can sustain at the given speed, after drag [m/s²]."""
        v = self.max_speed_mps if speed_mps is None else speed_mps
        drag = self.linear_damping_nspm * v + self.quadratic_damping_ns2pm2 * v * v
        return max(0.0, (self.max_planar_force_n() - drag) / self.effective_mass_kg)


REFERENCE_VESSEL = VesselConstants()
