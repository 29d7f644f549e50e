"""The hardware seam. The agent reads sensors and drives actuators only through a ``Backend``.

In: an RTK-GPS fix at 10 Hz (position and velocity, stamped with its measurement epoch) and an IMU at
100 Hz. Out: four thruster commands, three light zones and the jet. GPS time and its quality come from the
GNSS receiver as well. ``wow_vessel.sim.backend`` simulates all of it; ``wow_vessel.pi`` drives the
Raspberry Pi's devices.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import numpy.typing as npt
from wow_proto.telemetry import ClockStatus, VesselFault
from wow_proto.timebase import GpsSeconds

F64 = npt.NDArray[np.float64]
U8 = npt.NDArray[np.uint8]


@dataclass(frozen=True, slots=True)
class GnssFix:
    t_s: float
    """When the position was true [s; GPS time of the measurement epoch]."""
    pos_m: F64
    """[m; local ENU]"""
    vel_mps: F64
    """[m/s; local ENU]"""
    pos_std_m: float
    vel_std_mps: float


@dataclass(frozen=True, slots=True)
class ImuSample:
    t_s: float
    """[s; GPS time]"""
    gyro_z_radps: float
    """Yaw rate plus bias and noise [rad/s]."""
    accel_mps2: F64
    """Planar specific force in the body frame plus bias and noise [m/s²]."""


@dataclass(frozen=True, slots=True)
class ClockReading:
    gps_s: GpsSeconds
    """[s; GPS time]"""
    status: ClockStatus


@dataclass(frozen=True, slots=True)
class Actuation:
    thrust_n: F64
    """Front-left, front-right, rear-left, rear-right [N]; positive pushes the hull forward-ish."""
    lights_rgbi: U8
    """[3 zones (internal, waterline, submersible) × (r, g, b, intensity·255)]"""
    jet_on: bool
    jet_height_m: float
    """Nozzle height set-point [m; 0–6]."""


@dataclass
class SensorBatch:
    imu: list[ImuSample] = field(default_factory=list)
    gnss: list[GnssFix] = field(default_factory=list)


DARK = np.zeros((3, 4), dtype=np.uint8)


class Backend(Protocol):
    def clock(self) -> ClockReading:
        """GPS time now, from the receiver (PPS-disciplined on hardware)."""
        ...

    def actuate(self, out: Actuation) -> None:
        """Apply thrusts, lights and jet until the next call."""
        ...

    def battery_soc(self) -> float:
        """State of charge [1; 0–1]."""
        ...

    def battery_voltage_v(self) -> float:
        """Pack voltage [V]."""
        ...

    def rtcm(self, frame: bytes) -> None:
        """Hand an RTCM3 correction frame to the GNSS receiver."""
        ...

    def device_faults(self) -> frozenset[VesselFault]:
        """What is wrong with the devices now (the agent applies the failsafes)."""
        ...
