"""Simulated hulls: physics at 100 Hz for one boat or a whole fleet on the same water, sensor readings out,
truth kept apart for scoring only.

A fleet shares one environment (the same waves, wind and current, felt at each hull's position) and is
stepped as arrays, so hundreds of hulls cost little more than one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from wow_proto.vessel import VesselConstants

from wow_vessel.backend import SensorBatch
from wow_vessel.sim.environment import Environment
from wow_vessel.sim.hull import Hull, initial_state
from wow_vessel.sim.scenario import Scenario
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


def _world_velocity(s: F64) -> F64:
    c, sn = np.cos(s[:, 2]), np.sin(s[:, 2])
    return np.stack([c * s[:, 3] - sn * s[:, 4], sn * s[:, 3] + c * s[:, 4]], axis=1)


class SimFleet:
    def __init__(
        self,
        scenario: Scenario,
        vessel: VesselConstants,
        poses: list[tuple[float, float, float]],
        *,
        seed: int = 0,
        sensors: SensorConfig | None = None,
    ) -> None:
        """poses: each hull's start (x [m; ENU], y [m; ENU], heading [rad])."""
        rng = np.random.default_rng(seed)
        self.n = len(poses)
        self.hull = Hull(vessel)
        self.env = Environment(scenario, vessel, rng)
        self.sensors = Sensors(sensors or SensorConfig(), rng, self.n)
        self.state = np.array([initial_state(*p) for p in poses])
        self.t_s = 0.0
        self.dt_s = 1.0 / PHYSICS_HZ
        self.stamp_offset_s = np.zeros(self.n)
        """Added to every sensor time stamp: the simulation's GPS epoch plus any injected clock error [s]."""
        self._steps = 0
        self._gnss_every = round(PHYSICS_HZ / self.sensors.cfg.gnss_rate_hz)

    def step(self, thrust_cmd_n: F64) -> list[SensorBatch]:
        """Advance one physics step under the commanded thrusts (n, 4); return each hull's sensor output."""
        s, dt = self.state, self.dt_s
        loads = self.env.loads(s[:, :2], _world_velocity(s), self.t_s)
        new = self.hull.step(s, thrust_cmd_n, loads, dt)
        deriv = self.hull.derivative(new, thrust_cmd_n, loads)
        self.state, self.t_s = new, self.t_s + dt
        self.env.advance(dt)
        self._steps += 1
        # Body-frame specific force of planar motion: ν̇ plus the centripetal terms, as an accelerometer sees.
        u, v, r = new[:, 3], new[:, 4], new[:, 5]
        accel_body = np.stack([deriv[:, 3] - v * r, deriv[:, 4] + u * r], axis=1)
        imu = self.sensors.imu(self.t_s, r, accel_body, dt, self.stamp_offset_s)
        if self._steps % self._gnss_every == 0:
            self.sensors.gnss(self.t_s, new[:, :2], _world_velocity(new), self.stamp_offset_s)
        return [
            SensorBatch([imu[i]], self.sensors.deliverable(i, self.t_s + float(self.stamp_offset_s[i])))
            for i in range(self.n)
        ]

    def truth(self, i: int = 0) -> Truth:
        s = self.state[i]
        x, y, psi, u, v, r = (float(a) for a in s[:6])
        return Truth(self.t_s, x, y, psi, u, v, r, s[6:10].copy())

    def positions(self) -> F64:
        """Ground-truth positions (n, 2) [m; ENU], for scoring only."""
        return np.array(self.state[:, :2], dtype=np.float64)


class SimVessel:
    """One simulated hull: a fleet of one, with single-boat signatures."""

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
        self.fleet = SimFleet(scenario, vessel, [(x_m, y_m, heading_rad)], seed=seed, sensors=sensors)

    @property
    def t_s(self) -> float:
        return self.fleet.t_s

    @property
    def state(self) -> F64:
        return np.asarray(self.fleet.state[0], dtype=np.float64)

    def step(self, thrust_cmd_n: F64) -> SensorBatch:
        return self.fleet.step(np.asarray(thrust_cmd_n, dtype=np.float64)[None, :])[0]

    def truth(self) -> Truth:
        return self.fleet.truth(0)
