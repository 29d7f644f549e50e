"""The IMU's and the pack monitor's registers, answered from the simulated hull at the bus interface.

Each model answers exactly the transfers the datasheet defines (BST-BMI088-DS001, TI SBOS547) for what
the driver uses: ids, soft reset, power, range and rate registers, the self-tests, the data registers.
A fault turns a model into a broken part: an unplugged IMU reads all ones, a dead monitor NACKs.
"""

from __future__ import annotations

import errno
import math
import threading
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

G = 9.80665
ACC_ID, GYRO_ID = 0x1E, 0x0F


def _le16(v: float) -> list[int]:
    raw = max(-32768, min(32767, round(v))) & 0xFFFF
    return [raw & 0xFF, raw >> 8]


@dataclass
class ImuState:
    """The hull's latest true-plus-noise IMU sample, written by the physics thread."""

    gyro_z_radps: float = 0.0
    accel_x_mps2: float = 0.0
    accel_y_mps2: float = 0.0
    unplugged: bool = False
    lock: threading.Lock = field(default_factory=threading.Lock)


class _Die(ABC):
    """One BMI088 die on its chip select: bit 7 of the first byte reads, else writes; `dummy` bytes come
    back before a read's data (one on the accelerometer, none on the gyroscope)."""

    dummy = 0

    def __init__(self, state: ImuState) -> None:
        self.state = state
        self.regs: dict[int, int] = self.reset()

    @abstractmethod
    def reset(self) -> dict[int, int]:
        """The die's registers after power-up or a soft reset."""

    def xfer2(self, data: list[int]) -> list[int]:
        if self.state.unplugged:
            return [0xFF] * len(data)
        reg = data[0] & 0x7F
        if not data[0] & 0x80:
            if len(data) > 1:
                self.write(reg, data[1])
            return [0] * len(data)
        return [0] * (1 + self.dummy) + self.read(reg, len(data) - 1 - self.dummy)

    def write(self, reg: int, value: int) -> None:
        self.regs[reg] = value

    def read(self, reg: int, n: int) -> list[int]:
        return [self.regs.get(reg + k, 0) for k in range(n)]


class AccDie(_Die):
    """The BMI088 accelerometer."""

    dummy = 1

    def reset(self) -> dict[int, int]:
        return {0x41: 0x01, 0x6D: 0x00}

    def write(self, reg: int, value: int) -> None:
        self.regs = self.reset() if reg == 0x7E and value == 0xB6 else {**self.regs, reg: value}

    def read(self, reg: int, n: int) -> list[int]:
        if reg == 0x00:
            return [ACC_ID] + [0] * (n - 1)
        if reg == 0x12:
            return self._data()[:n]
        return super().read(reg, n)

    def _data(self) -> list[int]:
        lsb_per_mps2 = 32768.0 / (1.5 * 2.0 ** (self.regs[0x41] + 1) * G)
        st = self.regs[0x6D]
        if st in (0x0D, 0x09):  # self-test: the datasheet's deflection, both ways
            sign = 1.0 if st == 0x0D else -1.0
            ax = ay = sign * 1.5 * G
            az = sign * 0.8 * G
        else:
            with self.state.lock:
                ax, ay, az = self.state.accel_x_mps2, self.state.accel_y_mps2, G
        return [*_le16(ax * lsb_per_mps2), *_le16(ay * lsb_per_mps2), *_le16(az * lsb_per_mps2)]


class GyroDie(_Die):
    """The BMI088 gyroscope."""

    def reset(self) -> dict[int, int]:
        return {0x0F: 0x00, 0x3C: 0x10}

    def write(self, reg: int, value: int) -> None:
        # BIST: trigger bit 0 reads back as ready (bit 1), passed (bit 2 clear), rate ok (bit 4).
        self.regs[reg] = 0x12 if reg == 0x3C and value & 0x01 else value

    def read(self, reg: int, n: int) -> list[int]:
        if reg == 0x00:
            return [GYRO_ID] + [0] * (n - 1)
        if reg == 0x02:
            return self._data()[:n]
        return super().read(reg, n)

    def _data(self) -> list[int]:
        full_dps = 2000.0 / 2 ** self.regs[0x0F]
        with self.state.lock:
            gz = self.state.gyro_z_radps
        return [0, 0, 0, 0, *_le16(math.degrees(gz) / full_dps * 32768.0)]


@dataclass
class PackState:
    volts: float = 16.0
    amps: float = 1.5
    nack: bool = False
    lock: threading.Lock = field(default_factory=threading.Lock)


class BusError(OSError):
    pass


class Ina226Model:
    """The INA226: big-endian 16-bit registers; current in the LSB the calibration register implies."""

    def __init__(self, state: PackState, address: int = 0x40, shunt_ohm: float = 0.0005) -> None:
        self.state, self.address, self.shunt_ohm = state, address, shunt_ohm
        self.regs = {0x00: 0x4127, 0x05: 0x0000, 0xFE: 0x5449, 0xFF: 0x2260}

    def _check(self, address: int) -> None:
        if self.state.nack or address != self.address:
            raise BusError(errno.EREMOTEIO, "Remote I/O error (NACK)")

    def read(self, address: int, register: int, length: int) -> list[int]:
        self._check(address)
        value = self._value(register)
        return [(value >> 8) & 0xFF, value & 0xFF][:length]

    def write(self, address: int, register: int, data: list[int]) -> None:
        self._check(address)
        if len(data) == 2:
            self.regs[register] = (data[0] << 8) | data[1]

    def _value(self, register: int) -> int:
        with self.state.lock:
            volts, amps = self.state.volts, self.state.amps
        if register == 0x02:
            return round(volts / 1.25e-3) & 0xFFFF
        if register == 0x04:
            cal = self.regs[0x05]
            if cal == 0:
                return 0  # uncalibrated: the datasheet's current register stays zero
            lsb = 0.00512 / (cal * self.shunt_ohm)
            return round(amps / lsb) & 0xFFFF
        return self.regs.get(register, 0)
