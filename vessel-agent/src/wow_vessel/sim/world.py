"""One simulated vessel: physics at 100 Hz, sensor readings out, truth kept apart for scoring only."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from wow_proto.vessel import VesselConstants

from wow_vessel.sim.environment import Environment
from wow_vessel.sim.hull import Hull, initial_state
from wow_vessel.sim.scenario import Scenario
from wow_vessel.backend import SensorBatch
from wow_vessel.sim.sensors import SensorConfig, Sensors

F64 = npt.NDArray[np.float64]
PHYSICS_HZ = 100.0


@dataclass(frozen=True)
class Truth:
    """Ground truth. Only the scoring side of a simulation may read it, never the agent."""

    t_s: float
    x_m: float
    y_m: float
    heading_rad: float
    surge_mps: float
    sway_mps: float
    yaw_rate_radps: float
    thrust_n: F64


class SimVessel:
    def __init__(
        self,
        scenario: Scenario,
        vessel: VesselConstants,
        *,
        seed: int = 0,
        x_m: float = 0.0,
        y_m: float = 0.0,
        heading_rad: float = 0.0,
        sensors: SensorConfig | None = None,
    ) -> None:
        rng = np.random.default_rng(seed)
        self.hull = Hull(vessel)
        self.env = Environment(scenario, vessel, rng)
        self.sensors = Sensors(sensors or SensorConfig(), rng)
        self.state = initial_state(x_m, y_m, heading_rad)
        self.t_s = 0.0
        self.dt_s = 1.0 / PHYSICS_HZ
        self._steps = 0
        self._gnss_every = round(PHYSICS_HZ / self.sensors.cfg.gnss_rate_hz)

    def world_velocity(self, s: F64) -> F64:
        c, sn = np.cos(s[2]), np.sin(s[2])
        return np.array([c * s[3] - sn * s[4], sn * s[3] + c * s[4]])

    def step(self, thrust_cmd_n: F64) -> SensorBatch:
        """Advance one physics step under the commanded thrusts; return what the sensors produced."""
        s = self.state
        loads = self.env.loads(s[:2], self.world_velocity(s), self.t_s)
        new = self.hull.step(s, thrust_cmd_n, loads, self.dt_s)
        deriv = self.hull.derivative(new, thrust_cmd_n, loads)
        self.state, self.t_s = new, self.t_s + self.dt_s
        self.env.advance(self.dt_s)
        self._steps += 1
        out = SensorBatch()
        # Body-frame specific force of planar motion: ν̇ plus the centripetal terms, as an accelerometer sees.
        u, v, r = new[3:6]
        accel_body = np.array([deriv[3] - v * r, deriv[4] + u * r])
        out.imu.append(self.sensors.imu(self.t_s, float(new[5]), accel_body, self.dt_s))
        if self._steps % self._gnss_every == 0:
            self.sensors.gnss(self.t_s, new[:2].copy(), self.world_velocity(new))
        out.gnss = self.sensors.deliverable(self.t_s)
        return out

    def truth(self) -> Truth:
        s = self.state
        return Truth(
            self.t_s,
            float(s[0]),
            float(s[1]),
            float(s[2]),
            float(s[3]),
            float(s[4]),
            float(s[5]),
            s[6:10].copy(),
        )
