"""The Bosch BMI088 IMU on SPI (spidev): start-up, self-test, ranges and 100 Hz planar samples.

The BMI088 is two dies behind two chip selects. The accelerometer answers a read with one dummy byte
before the data and starts in I²C mode until it sees a rising edge on its chip select (a dummy read), and
must be switched on (ACC_PWR_CTRL) before it measures. The gyroscope answers at once. Register numbers,
values and the self-test limits are the datasheet's (BST-BMI088-DS001).

Mounting: the IMU's x points to the bow, y to port, z up, so the body frame's planar specific force is
(a_x, a_y) and the yaw rate is ω_z. An unplugged or dead bus reads all ones (0xFF): the chip ids are
checked at start and every CHECK_EVERY samples, so that is a named fault and not a quiet zero.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

G = 9.80665
ACC_CHIP_ID, GYRO_CHIP_ID = 0x1E, 0x0F
ACC_REG_ID, ACC_REG_DATA, ACC_REG_CONF, ACC_REG_RANGE = 0x00, 0x12, 0x40, 0x41
ACC_REG_SELF_TEST, ACC_REG_PWR_CONF, ACC_REG_PWR_CTRL, ACC_REG_SOFTRESET = 0x6D, 0x7C, 0x7D, 0x7E
GYRO_REG_ID, GYRO_REG_DATA, GYRO_REG_RANGE, GYRO_REG_BANDWIDTH = 0x00, 0x02, 0x0F, 0x10
GYRO_REG_LPM1, GYRO_REG_SOFTRESET, GYRO_REG_SELF_TEST = 0x11, 0x14, 0x3C
SOFTRESET = 0xB6
ACC_CONF_100HZ = 0xA8
"""Normal bandwidth, 100 Hz output data rate."""
ACC_CONF_1600HZ = 0xA7
"""For the self-test, as the datasheet asks."""
ACC_RANGE_6G, ACC_RANGE_24G = 0x01, 0x03
GYRO_RANGE_500DPS = 0x02
GYRO_BW_100HZ = 0x07
"""100 Hz output data rate, 32 Hz filter bandwidth."""
SELF_TEST_MIN_MG = (1000.0, 1000.0, 500.0)
"""Least positive-minus-negative self-test response per axis (x, y, z) [mg]."""
CHECK_EVERY = 10


class SpiDevice(Protocol):
    """What the driver needs of one spidev.SpiDev opened on a chip select (and the emulator answers)."""

    def xfer2(self, values: list[int]) -> list[int]: ...


class ImuError(OSError):
    """The IMU does not answer, is not a BMI088 or failed its self-test."""


def acc_mps2(raw: int, range_code: int) -> float:
    """Datasheet: a [mg] = raw / 32768 · 1000 · 2^(range + 1) · 1.5."""
    return float(raw / 32768.0 * 1000.0 * 2.0 ** (range_code + 1) * 1.5 * 1e-3 * G)


def gyro_radps(raw: int, range_code: int) -> float:
    """±2000 °/s at code 0, halving with each code up to ±125 °/s at 4."""
    full_dps = 2000.0 / 2**range_code
    return math.radians(raw / 32768.0 * full_dps)


def _int16(lo: int, hi: int) -> int:
    v = lo | (hi << 8)
    return v - 0x10000 if v & 0x8000 else v


@dataclass(frozen=True)
class ImuReading:
    gyro_z_radps: float
    accel_xy_mps2: tuple[float, float]
    accel_z_mps2: float


class Bmi088:
    def __init__(
        self,
        acc: SpiDevice,
        gyro: SpiDevice,
        sleep: Callable[[float], None] = time.sleep,
        acc_range: int = ACC_RANGE_6G,
        gyro_range: int = GYRO_RANGE_500DPS,
    ) -> None:
        self.acc, self.gyro, self.sleep = acc, gyro, sleep
        self.acc_range, self.gyro_range = acc_range, gyro_range
        self._reads = 0

    # ---- registers ---------------------------------------------------------------------------------
    def _acc_read(self, reg: int, n: int = 1) -> list[int]:
        return self.acc.xfer2([reg | 0x80, 0, *([0] * n)])[2:]  # address, dummy byte, data

    def _gyro_read(self, reg: int, n: int = 1) -> list[int]:
        return self.gyro.xfer2([reg | 0x80, *([0] * n)])[1:]

    def _acc_write(self, reg: int, value: int) -> None:
        self.acc.xfer2([reg & 0x7F, value])

    def _gyro_write(self, reg: int, value: int) -> None:
        self.gyro.xfer2([reg & 0x7F, value])

    # ---- start-up ----------------------------------------------------------------------------------
    def start(self, self_test: bool = True) -> None:
        """Reset both dies, check who they are, self-test them, and set 100 Hz with the chosen ranges."""
        self._gyro_write(GYRO_REG_SOFTRESET, SOFTRESET)
        self._acc_write(ACC_REG_SOFTRESET, SOFTRESET)
        self.sleep(0.05)
        self._acc_read(ACC_REG_ID)  # the rising edge that puts the accelerometer in SPI mode
        self.check_ids()
        if self_test:
            self.self_test()
        self._configure()

    def check_ids(self) -> None:
        acc_id, gyro_id = self._acc_read(ACC_REG_ID)[0], self._gyro_read(GYRO_REG_ID)[0]
        if acc_id == 0xFF and gyro_id == 0xFF:
            raise ImuError("IMU not answering: the SPI bus reads all ones (unplugged?)")
        if acc_id != ACC_CHIP_ID or gyro_id != GYRO_CHIP_ID:
            raise ImuError(f"not a BMI088: accelerometer id 0x{acc_id:02x}, gyroscope id 0x{gyro_id:02x}")

    def _configure(self) -> None:
        self._acc_write(ACC_REG_PWR_CONF, 0x00)  # active
        self._acc_write(ACC_REG_PWR_CTRL, 0x04)  # accelerometer on
        self.sleep(0.005)
        self._acc_write(ACC_REG_CONF, ACC_CONF_100HZ)
        self._acc_write(ACC_REG_RANGE, self.acc_range)
        self._gyro_write(GYRO_REG_RANGE, self.gyro_range)
        self._gyro_write(GYRO_REG_BANDWIDTH, GYRO_BW_100HZ)
        self._gyro_write(GYRO_REG_LPM1, 0x00)  # normal mode

    def self_test(self) -> None:
        """The datasheet's self-tests: the accelerometer's field deflection both ways, the gyro's BIST."""
        self._acc_write(ACC_REG_PWR_CONF, 0x00)
        self._acc_write(ACC_REG_PWR_CTRL, 0x04)
        self._acc_write(ACC_REG_RANGE, ACC_RANGE_24G)
        self._acc_write(ACC_REG_CONF, ACC_CONF_1600HZ)
        self.sleep(0.002)
        self._acc_write(ACC_REG_SELF_TEST, 0x0D)  # positive
        self.sleep(0.05)
        plus = self._acc_xyz_mg(ACC_RANGE_24G)
        self._acc_write(ACC_REG_SELF_TEST, 0x09)  # negative
        self.sleep(0.05)
        minus = self._acc_xyz_mg(ACC_RANGE_24G)
        self._acc_write(ACC_REG_SELF_TEST, 0x00)
        short = [
            f"{axis} {p - m:.0f} mg < {least:.0f}"
            for axis, p, m, least in zip("xyz", plus, minus, SELF_TEST_MIN_MG, strict=True)
            if p - m < least
        ]
        if short:
            raise ImuError(f"accelerometer self-test failed: {', '.join(short)}")
        self._gyro_write(GYRO_REG_SELF_TEST, 0x01)
        for _ in range(20):
            self.sleep(0.005)
            status = self._gyro_read(GYRO_REG_SELF_TEST)[0]
            if status & 0x02:  # bist_rdy
                if status & 0x04:  # bist_fail
                    raise ImuError("gyroscope self-test failed")
                break
        else:
            raise ImuError("gyroscope self-test did not finish")
        self._acc_write(ACC_REG_SOFTRESET, SOFTRESET)  # the datasheet resets after the self-test
        self.sleep(0.05)
        self._acc_read(ACC_REG_ID)

    def _acc_xyz_mg(self, range_code: int) -> tuple[float, float, float]:
        b = self._acc_read(ACC_REG_DATA, 6)
        raw = (_int16(b[0], b[1]), _int16(b[2], b[3]), _int16(b[4], b[5]))
        return tuple(acc_mps2(r, range_code) / G * 1000.0 for r in raw)  # type: ignore[return-value]

    # ---- samples -----------------------------------------------------------------------------------
    def read(self) -> ImuReading:
        """One sample (call at 100 Hz): yaw rate [rad/s] and specific force [m/s²; body frame]."""
        self._reads += 1
        if self._reads % CHECK_EVERY == 0:
            self.check_ids()
        a = self._acc_read(ACC_REG_DATA, 6)
        g = self._gyro_read(GYRO_REG_DATA, 6)
        if all(b == 0xFF for b in a + g):  # gravity alone keeps a live accelerometer's z far from -1
            raise ImuError("IMU not answering: the SPI bus reads all ones (unplugged?)")
        ax, ay, az = (acc_mps2(_int16(a[i], a[i + 1]), self.acc_range) for i in (0, 2, 4))
        gz = gyro_radps(_int16(g[4], g[5]), self.gyro_range)
        return ImuReading(gyro_z_radps=gz, accel_xy_mps2=(ax, ay), accel_z_mps2=az)

    def planar(self) -> tuple[float, np.ndarray]:
        """(yaw rate [rad/s], planar specific force [m/s²; body frame]) as the agent's ImuSample wants."""
        r = self.read()
        return r.gyro_z_radps, np.array(r.accel_xy_mps2)
