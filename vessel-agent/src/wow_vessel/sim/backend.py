"""The SITL backend: simulated hulls, their sensors, GPS clocks and batteries, behind the Backend seam.

``SitlFleet`` owns the water and steps every hull together; each boat's agent sees only its own
``SitlBackend``, exactly the interface a Pi backend offers.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from wow_proto.telemetry import ClockStatus, VesselFault
from wow_proto.timebase import GpsSeconds
from wow_proto.vessel import VesselConstants

from wow_vessel.backend import DARK, Actuation, ClockReading, SensorBatch
from wow_vessel.sim.scenario import Scenario
from wow_vessel.sim.sensors import SensorConfig
from wow_vessel.sim.world import SimFleet, Truth

F64 = npt.NDArray[np.float64]
SIM_GPS_EPOCH_S = 1_450_000_000.0
"""GPS time at simulation time zero [s; GPS time] (late 2025): any fixed value works; this is plausible."""
_IDLE = Actuation(np.zeros(4), DARK, False, 0.0)


@dataclass(frozen=True)
class BatteryModel:
    """A pack that drains with time and thrust: enough to exercise the low-battery failsafe."""

    idle_per_s: float = 1.0 / 3600 / 3
    """Drain at rest: three hours on a charge [1/s]."""
    per_newton_s: float = 1.0 / 3600 / 3 / 40
    """Extra drain per newton of total thrust [1/(N·s)]."""
    full_v: float = 16.8
    empty_v: float = 13.2

    def drained(self, soc: F64, thrust_n: F64, dt_s: float) -> F64:
        """States of charge (n,) after dt_s under thrusts (n, 4)."""
        used = self.idle_per_s + self.per_newton_s * np.abs(thrust_n).sum(axis=1)
        return np.asarray(np.maximum(0.0, soc - used * dt_s), dtype=np.float64)

    def voltage_v(self, soc: float) -> float:
        return self.empty_v + (self.full_v - self.empty_v) * soc


class _Battery:
    """One boat's view of the fleet's pack states."""

    def __init__(self, fleet: SitlFleet, index: int) -> None:
        self._fleet, self._i = fleet, index

    @property
    def soc(self) -> float:
        return float(self._fleet.soc[self._i])

    @soc.setter
    def soc(self, value: float) -> None:
        self._fleet.soc[self._i] = value


class SitlBackend:
    """One boat's view of the simulation."""

    def __init__(self, fleet: SitlFleet, index: int) -> None:
        self._fleet, self.index = fleet, index
        self.battery = _Battery(fleet, index)
        self.clock_status = ClockStatus.SYNCED
        self.out: Actuation = _IDLE
        self.rtcm_frames = 0
        self.faults: frozenset[VesselFault] = frozenset()
        """Device faults injected by a test (the simulated devices never fail by themselves)."""

    @property
    def clock_offset_s(self) -> float:
        """Injected receiver clock error [s]."""
        return float(self._fleet.sim.stamp_offset_s[self.index]) - self._fleet.gps_epoch_s

    @clock_offset_s.setter
    def clock_offset_s(self, value: float) -> None:
        self._fleet.sim.stamp_offset_s[self.index] = self._fleet.gps_epoch_s + value

    def clock(self) -> ClockReading:
        gps = self._fleet.sim.t_s + float(self._fleet.sim.stamp_offset_s[self.index])
        return ClockReading(GpsSeconds(gps), self.clock_status)

    def actuate(self, out: Actuation) -> None:
        self.out = out

    def battery_soc(self) -> float:
        return self.battery.soc

    def battery_voltage_v(self) -> float:
        return self._fleet.pack.voltage_v(self.battery.soc)

    def rtcm(self, frame: bytes) -> None:
        self.rtcm_frames += 1

    def device_faults(self) -> frozenset[VesselFault]:
        return self.faults

    def truth(self) -> Truth:
        """Ground truth, for scoring only: the agent never sees it."""
        return self._fleet.sim.truth(self.index)


class SitlFleet:
    def __init__(
        self,
        scenario: Scenario,
        vessel: VesselConstants,
        poses: list[tuple[float, float, float]],
        *,
        seed: int = 0,
        sensors: SensorConfig | None = None,
        gps_epoch_s: float = SIM_GPS_EPOCH_S,
    ) -> None:
        """gps_epoch_s: GPS time at simulation zero [s; GPS time]; a real-time run passes the real one."""
        self.sim = SimFleet(scenario, vessel, poses, seed=seed, sensors=sensors)
        self.gps_epoch_s = gps_epoch_s
        self.sim.stamp_offset_s[:] = gps_epoch_s
        self.pack = BatteryModel()
        self.soc = np.ones(len(poses))
        """State of charge per boat [1]."""
        self.backends = [SitlBackend(self, i) for i in range(len(poses))]

    def step(self) -> list[SensorBatch]:
        """Advance every hull one physics step under its backend's last actuation."""
        thrust = np.array([b.out.thrust_n for b in self.backends])
        batches = self.sim.step(thrust)
        self.soc = self.pack.drained(self.soc, thrust, self.sim.dt_s)
        return batches

    @property
    def t_s(self) -> float:
        """Simulation time [s; since the simulation began]."""
        return self.sim.t_s

    def truth_poses(self) -> F64:
        """Ground truth (n, 3): x [m; ENU], y [m; ENU], heading [rad], for scoring only."""
        return np.array(self.sim.state[:, :3], dtype=np.float64)


class SitlSource:
    """One simulated boat as a sensor source for ``AgentRuntime``: each poll advances the physics one step,
    paced to `speed` × real time (0 runs as fast as the CPU allows)."""

    def __init__(
        self,
        fleet: SitlFleet,
        index: int = 0,
        speed: float = 1.0,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.fleet, self.index = fleet, index
        self._clock, self._sleep = clock, sleep
        self._pace: tuple[float, float | None] = (speed, None)
        """(× real time, wall time at simulation zero); replaced whole, so another thread can change it."""

    def set_speed(self, speed: float) -> None:
        """Change the pace (from any thread): one assignment, read once per poll."""
        self._pace = (speed, None)

    @property
    def speed(self) -> float:
        return self._pace[0]

    def poll(self) -> SensorBatch:
        speed, t0 = self._pace
        if speed > 0 and t0 is None:
            t0 = self._clock() - self.fleet.t_s / speed
            self._pace = (speed, t0)
        batch = self.fleet.step()[self.index]
        if speed > 0 and t0 is not None:
            ahead = t0 + self.fleet.t_s / speed - self._clock()
            if ahead > 0:
                self._sleep(ahead)
        return batch
