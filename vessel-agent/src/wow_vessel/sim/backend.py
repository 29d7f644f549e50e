"""The SITL backend: a simulated hull, its sensors, a GPS clock and a battery, behind the Backend seam."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from wow_proto.telemetry import ClockStatus
from wow_proto.timebase import GpsSeconds
from wow_proto.vessel import VesselConstants

from wow_vessel.backend import Actuation, ClockReading, SensorBatch
from wow_vessel.sim.scenario import Scenario
from wow_vessel.sim.world import SimVessel, Truth

SIM_GPS_EPOCH_S = 1_450_000_000.0
"""GPS time at simulation time zero [s; GPS time] (late 2025): any fixed value works, this one is plausible."""


@dataclass
class BatteryModel:
    """A pack that drains with time and thrust: enough to exercise the low-battery failsafe."""

    soc: float = 1.0
    """State of charge [1]."""
    idle_per_s: float = 1.0 / 3600 / 3
    """Drain at rest: three hours on a charge [1/s]."""
    per_newton_s: float = 1.0 / 3600 / 3 / 40
    """Extra drain per newton of total thrust [1/(N·s)]."""
    full_v: float = 16.8
    empty_v: float = 13.2

    def drain(self, thrust_n: np.ndarray, dt_s: float) -> None:
        used = self.idle_per_s + self.per_newton_s * float(np.sum(np.abs(thrust_n)))
        self.soc = max(0.0, self.soc - used * dt_s)

    @property
    def voltage_v(self) -> float:
        return self.empty_v + (self.full_v - self.empty_v) * self.soc


class SitlBackend:
    def __init__(
        self,
        scenario: Scenario,
        vessel: VesselConstants,
        *,
        seed: int,
        x_m: float,
        y_m: float,
        heading_rad: float,
        battery_soc: float = 1.0,
    ) -> None:
        self.sim = SimVessel(scenario, vessel, seed=seed, x_m=x_m, y_m=y_m, heading_rad=heading_rad)
        self.battery = BatteryModel(soc=battery_soc)
        self.clock_offset_s = 0.0
        """Injected receiver clock error, to test stale-clock detection [s]."""
        self.clock_status = ClockStatus.SYNCED
        self._out: Actuation | None = None
        self.rtcm_frames = 0

    # ---- Backend -----------------------------------------------------------------------------------
    def clock(self) -> ClockReading:
        return ClockReading(GpsSeconds(SIM_GPS_EPOCH_S + self.sim.t_s + self.clock_offset_s), self.clock_status)

    def actuate(self, out: Actuation) -> None:
        self._out = out

    def battery_soc(self) -> float:
        return self.battery.soc

    def battery_voltage_v(self) -> float:
        return self.battery.voltage_v

    def rtcm(self, frame: bytes) -> None:
        self.rtcm_frames += 1

    # ---- simulation side ---------------------------------------------------------------------------
    def step(self) -> SensorBatch:
        """Advance the physics one step under the last actuation; sensor readings are stamped in GPS time."""
        thrust = self._out.thrust_n if self._out is not None else np.zeros(4)
        batch = self.sim.step(thrust)
        self.battery.drain(thrust, self.sim.dt_s)
        offset = SIM_GPS_EPOCH_S + self.clock_offset_s
        return SensorBatch(
            imu=[type(s)(s.t_s + offset, s.gyro_z_radps, s.accel_mps2) for s in batch.imu],
            gnss=[type(f)(f.t_s + offset, f.pos_m, f.vel_mps, f.pos_std_m, f.vel_std_mps) for f in batch.gnss],
        )

    def truth(self) -> Truth:
        """Ground truth, for scoring only: the agent never sees it."""
        return self.sim.truth()

    @property
    def last_actuation(self) -> Actuation | None:
        return self._out
