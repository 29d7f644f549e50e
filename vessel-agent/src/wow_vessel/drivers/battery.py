"""The pack monitor: a TI INA226 on I²C (smbus2), and the state of charge from voltage and current.

INA226 registers are 16-bit, most significant byte first (SMBus word reads are little-endian, so blocks
of two bytes are read and written instead). The current register reads in units of CURRENT_LSB once the
calibration register holds 0.00512 / (CURRENT_LSB · R_shunt) (datasheet, eq. 1); the bus voltage is
1.25 mV a bit whatever the calibration.

State of charge: at start, from the resting voltage through the pack's open-circuit curve; then by
counting coulombs, pulled gently back to the voltage curve while the current is small (under load the
voltage sags and says nothing about charge).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Protocol

import numpy as np

log = logging.getLogger(__name__)
REG_CONFIG, REG_SHUNT, REG_BUS, REG_CURRENT, REG_CALIBRATION = 0x00, 0x01, 0x02, 0x04, 0x05
REG_MANUFACTURER, REG_DIE = 0xFE, 0xFF
MANUFACTURER_TI, DIE_INA226 = 0x5449, 0x2260
CONFIG = 0x4527
"""Reserved bit 14 set, 16-sample averaging, 1.1 ms bus and shunt conversions, continuous shunt and bus."""
BUS_LSB_V = 1.25e-3
OCV_V = (12.0, 13.6, 14.4, 14.8, 15.2, 15.6, 16.0, 16.8)
"""Open-circuit voltage of the 4S Li-ion pack at each state of charge in OCV_SOC [V]."""
OCV_SOC = (0.0, 0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 1.0)
REST_A = 1.0
"""Below this current the voltage is trusted to pull the coulomb count back [A]."""
PULL_PER_S = 0.002
"""How fast (per second) the count is pulled towards the voltage curve at rest [1/s]."""


class I2cBus(Protocol):
    """What the driver needs of smbus2.SMBus (and what the emulator's bus answers)."""

    def read_i2c_block_data(self, i2c_addr: int, register: int, length: int) -> list[int]: ...

    def write_i2c_block_data(self, i2c_addr: int, register: int, data: list[int]) -> None: ...


class BatteryError(OSError):
    """The monitor does not answer (a NACK, a bus error) or is not an INA226."""


@dataclass(frozen=True)
class Shunt:
    resistance_ohm: float = 0.0005
    max_current_a: float = 80.0

    @property
    def current_lsb_a(self) -> float:
        return self.max_current_a / 32768.0

    @property
    def calibration(self) -> int:
        return min(round(0.00512 / (self.current_lsb_a * self.resistance_ohm)), 0x7FFF)


def soc_from_voltage(volts: float) -> float:
    """State of charge of a resting pack [1; 0–1] from its voltage, by the open-circuit curve."""
    return float(np.interp(volts, OCV_V, OCV_SOC))


class Ina226:
    def __init__(self, bus: I2cBus, address: int = 0x40, shunt: Shunt | None = None) -> None:
        self.bus, self.address, self.shunt = bus, address, shunt or Shunt()
        self.errors = 0

    def start(self) -> None:
        """Identify the chip, configure it and write the calibration; BatteryError if it is not there."""
        maker, die = self._read(REG_MANUFACTURER), self._read(REG_DIE)
        if maker != MANUFACTURER_TI or die & 0xFFF0 != DIE_INA226:
            raise BatteryError(f"I²C 0x{self.address:02x} is not an INA226 (ids 0x{maker:04x}, 0x{die:04x})")
        self._write(REG_CONFIG, CONFIG)
        self._write(REG_CALIBRATION, self.shunt.calibration)

    def voltage_v(self) -> float:
        return self._read(REG_BUS) * BUS_LSB_V

    def current_a(self) -> float:
        """Positive out of the pack [A]."""
        raw = self._read(REG_CURRENT)
        return (raw - 0x10000 if raw & 0x8000 else raw) * self.shunt.current_lsb_a

    def _read(self, register: int) -> int:
        try:
            hi, lo = self.bus.read_i2c_block_data(self.address, register, 2)
        except OSError as exc:
            self.errors += 1
            raise BatteryError(f"INA226 at 0x{self.address:02x} register 0x{register:02x}: {exc}") from exc
        return (hi << 8) | lo

    def _write(self, register: int, value: int) -> None:
        try:
            self.bus.write_i2c_block_data(self.address, register, [(value >> 8) & 0xFF, value & 0xFF])
        except OSError as exc:
            self.errors += 1
            raise BatteryError(f"INA226 at 0x{self.address:02x} register 0x{register:02x}: {exc}") from exc


@dataclass
class ChargeCounter:
    """State of charge by coulomb counting, started and kept honest by the voltage curve."""

    capacity_ah: float
    soc: float | None = None

    def update(self, volts: float, amps: float, dt_s: float) -> float:
        """One reading: pack voltage [V], current out of the pack [A], time since the last [s]."""
        if self.soc is None:
            self.soc = soc_from_voltage(volts)
            return self.soc
        soc = self.soc - amps * dt_s / (self.capacity_ah * 3600.0)
        if abs(amps) < REST_A:
            soc += (soc_from_voltage(volts) - soc) * min(PULL_PER_S * dt_s, 1.0)
        self.soc = float(np.clip(soc, 0.0, 1.0))
        return self.soc


class Battery:
    """The monitor and the counter together: what the backend reads; keeps the last good values through a
    bus error and says so (``healthy``)."""

    def __init__(self, monitor: Ina226, capacity_ah: float = 16.0) -> None:
        self.monitor, self.counter = monitor, ChargeCounter(capacity_ah)
        self.volts = self.amps = 0.0
        self.healthy = False

    def read(self, dt_s: float) -> float:
        """State of charge [1; 0–1] after one reading."""
        try:
            self.volts, self.amps = self.monitor.voltage_v(), self.monitor.current_a()
        except BatteryError as exc:
            if self.healthy:
                log.warning("battery monitor: %s", exc)
            self.healthy = False
            return self.counter.soc if self.counter.soc is not None else 0.0
        self.healthy = True
        return self.counter.update(self.volts, self.amps, dt_s)
