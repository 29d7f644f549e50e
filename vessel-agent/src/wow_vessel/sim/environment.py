"""Wind, current and waves acting on the hull.

- Wind: mean plus first-order Gauss–Markov gusts; force ½·ρ_air·C_d·A·|V_rel|² along the relative wind.
- Current: constant direction, speed varying slowly (sinusoid) about its mean; enters through the damping.
- Waves: a directional JONSWAP spectrum in deep water as a sum of components with random phases. The hull
  feels (ρ∇ + added mass) × the water-particle acceleration at the surface (Froude–Krylov with an added-mass
  correction), and the orbital velocity joins the current in the damping terms.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from wow_proto.vessel import VesselConstants

from wow_vessel.sim.hull import Loads
from wow_vessel.sim.scenario import Scenario

F64 = npt.NDArray[np.float64]
G = 9.81
RHO_WATER = 1000.0
RHO_AIR = 1.225
N_COMPONENTS = 48


def jonswap(omega: F64, hs_m: float, tp_s: float, gamma: float) -> F64:
    """JONSWAP spectral density S(ω) [m²·s], scaled so that 4·√(∫S dω) = Hs."""
    wp = 2 * math.pi / tp_s
    sigma = np.where(omega <= wp, 0.07, 0.09)
    shape = (
        omega**-5.0
        * np.exp(-1.25 * (wp / omega) ** 4)
        * gamma ** np.exp(-((omega - wp) ** 2) / (2 * sigma**2 * wp**2))
    )
    area = float(np.trapezoid(shape, omega))
    return np.asarray(shape * (hs_m / 4) ** 2 / area if area > 0 else shape * 0, dtype=np.float64)


class WaveField:
    def __init__(
        self,
        hs_m: float,
        tp_s: float,
        gamma: float,
        direction_rad: float,
        spread_rad: float,
        rng: np.random.Generator,
    ) -> None:
        wp = 2 * math.pi / tp_s
        edges = np.linspace(0.5 * wp, 3.5 * wp, N_COMPONENTS + 1)
        self.omega = (edges[:-1] + edges[1:]) / 2 + rng.uniform(-0.4, 0.4, N_COMPONENTS) * np.diff(edges)
        s = jonswap(self.omega, hs_m, tp_s, gamma)
        amp = np.sqrt(2 * s * np.diff(edges))
        # Jittered bins make Σ a²/2 differ slightly from ∫S; rescale so the field has exactly the asked Hs.
        m0 = float(np.sum(amp**2) / 2)
        self.amp = amp * (hs_m / 4 / math.sqrt(m0)) if m0 > 0 else amp
        self.k = self.omega**2 / G
        heading = direction_rad + rng.normal(0, spread_rad, N_COMPONENTS)
        self.dir = np.stack([np.cos(heading), np.sin(heading)], -1)
        self.phase = rng.uniform(0, 2 * math.pi, N_COMPONENTS)

    def kinematics(self, pos_m: F64, t_s: float) -> tuple[F64, F64]:
        """Horizontal orbital velocity [m/s] and acceleration [m/s²] at the surface, world frame, at one
        position (2,) or many (n, 2)."""
        arg = self.k * (pos_m @ self.dir.T) - self.omega * t_s + self.phase
        speed = self.amp * self.omega * np.cos(arg)
        accel = self.amp * self.omega**2 * np.sin(arg)
        return speed @ self.dir, accel @ self.dir

    def elevation(self, pos_m: F64, t_s: float) -> float:
        return float(np.sum(self.amp * np.cos(self.k * (self.dir @ pos_m) - self.omega * t_s + self.phase)))


class Environment:
    def __init__(self, scenario: Scenario, vessel: VesselConstants, rng: np.random.Generator) -> None:
        self.sc, self.vessel, self.rng = scenario, vessel, rng
        w = scenario.waves
        self.waves = WaveField(
            w.hs_m, w.tp_s, w.gamma, math.radians(w.direction_deg), math.radians(w.spreading_deg), rng
        )
        self.gust = 0.0
        self.wind_dir = np.array(
            [
                math.cos(math.radians(scenario.wind.direction_deg)),
                math.sin(math.radians(scenario.wind.direction_deg)),
            ]
        )
        self.current_dir = np.array(
            [
                math.cos(math.radians(scenario.current.direction_deg)),
                math.sin(math.radians(scenario.current.direction_deg)),
            ]
        )
        self.current_phase = rng.uniform(0, 2 * math.pi)
        self.wave_mass_kg = RHO_WATER * vessel.displaced_volume_m3 + vessel.added_mass_surge_kg

    def advance(self, dt_s: float) -> None:
        """Step the gust process (exact discretisation of the Gauss–Markov process)."""
        wind = self.sc.wind
        a = math.exp(-dt_s / wind.gust_time_constant_s)
        sigma = wind.gust_fraction * wind.mean_mps
        self.gust = a * self.gust + math.sqrt(1 - a * a) * sigma * float(self.rng.standard_normal())

    def wind_mps(self) -> F64:
        return self.wind_dir * max(0.0, self.sc.wind.mean_mps + self.gust)

    def current_mps(self, t_s: float) -> F64:
        c = self.sc.current
        swing = 1 + c.variation_fraction * math.sin(
            2 * math.pi * t_s / c.variation_period_s + self.current_phase
        )
        return self.current_dir * c.speed_mps * swing

    def loads(self, pos_m: F64, vel_mps: F64, t_s: float) -> Loads:
        """Loads at hulls for their positions and world velocities, one (2,) or many (n, 2)."""
        orbital_v, orbital_a = self.waves.kinematics(pos_m, t_s)
        rel_wind = self.wind_mps() - vel_mps
        speed = np.hypot(rel_wind[..., 0], rel_wind[..., 1])[..., None]
        wind_force = 0.5 * RHO_AIR * self.vessel.wind_drag_coeff * self.vessel.wind_area_m2 * speed * rel_wind
        wave_force = self.wave_mass_kg * orbital_a
        return Loads(self.current_mps(t_s) + orbital_v, wind_force + wave_force)
