"""The BMI088 driver against register-level stand-ins of its two dies on SPI."""

from __future__ import annotations

import math

import pytest
from wow_vessel.drivers.imu import (
    ACC_CONF_100HZ,
    ACC_RANGE_6G,
    GYRO_BW_100HZ,
    GYRO_RANGE_500DPS,
    Bmi088,
    G,
    ImuError,
    acc_mps2,
    gyro_radps,
)


def _le(raw: int) -> list[int]:
    raw &= 0xFFFF
    return [raw & 0xFF, raw >> 8]


class FakeAcc:
    """The accelerometer die: a dummy byte before read data; self-test deflects by ±deflection_mg."""

    def __init__(self, chip_id: int = 0x1E, deflection_mg: float = 1500.0) -> None:
        self.regs = {0x00: chip_id, 0x41: 0x01, 0x7D: 0x00}
        self.force = (0.5, -0.2, G)
        self.deflection_mg, self.dead = deflection_mg, False

    def _data(self) -> list[int]:
        rng = self.regs.get(0x41, 1)
        sign = {0x0D: 1.0, 0x09: -1.0}.get(self.regs.get(0x6D, 0), 0.0)
        out = []
        for axis, f in enumerate(self.force):
            mg = f / G * 1000.0 + sign * self.deflection_mg * (0.5 if axis == 2 else 1.0) * 1.2
            raw = round(mg / 1000.0 * 32768.0 / (2 ** (rng + 1) * 1.5)) if self.regs[0x7D] == 0x04 else 0
            out += _le(raw)
        return out

    def xfer2(self, values: list[int]) -> list[int]:
        if self.dead:
            return [0xFF] * len(values)
        reg = values[0] & 0x7F
        if values[0] & 0x80:
            data = self._data() if reg == 0x12 else [self.regs.get(reg, 0)] * (len(values) - 2)
            return [0, 0, *data[: len(values) - 2]]
        self.regs[reg] = values[1]
        return [0, 0]


class FakeGyro:
    def __init__(self, fails: bool = False) -> None:
        self.regs = {0x00: 0x0F, 0x0F: 0x00}
        self.rate_radps, self.fails, self.dead = 0.3, fails, False

    def xfer2(self, values: list[int]) -> list[int]:
        if self.dead:
            return [0xFF] * len(values)
        reg = values[0] & 0x7F
        if values[0] & 0x80:
            if reg == 0x02:
                full = 2000.0 / 2 ** self.regs[0x0F]
                raw = round(math.degrees(self.rate_radps) / full * 32768.0)
                return [0, *_le(0), *_le(0), *_le(raw)]
            return [0, self.regs.get(reg, 0)]
        self.regs[reg] = values[1]
        if reg == 0x3C and values[1] & 0x01:
            self.regs[0x3C] = 0x02 | (0x04 if self.fails else 0x00)
        return [0, 0]


def _imu(acc: FakeAcc | None = None, gyro: FakeGyro | None = None) -> tuple[Bmi088, FakeAcc, FakeGyro]:
    a, g = acc or FakeAcc(), gyro or FakeGyro()
    return Bmi088(a, g, sleep=lambda _s: None), a, g


def test_start_self_tests_configures_100_hz_and_reads_planar_samples() -> None:
    imu, acc, gyro = _imu()
    imu.start()
    assert acc.regs[0x40] == ACC_CONF_100HZ and acc.regs[0x41] == ACC_RANGE_6G and acc.regs[0x7D] == 0x04
    assert gyro.regs[0x0F] == GYRO_RANGE_500DPS and gyro.regs[0x10] == GYRO_BW_100HZ
    r = imu.read()
    assert r.gyro_z_radps == pytest.approx(0.3, abs=1e-3)
    assert r.accel_xy_mps2 == pytest.approx((0.5, -0.2), abs=2e-3) and r.accel_z_mps2 == pytest.approx(
        G, abs=2e-3
    )


def test_scale_factors_are_the_datasheet_s() -> None:
    assert acc_mps2(32767, 0x03) == pytest.approx(24 * G, rel=1e-4)  # ±24 g
    assert acc_mps2(-32768, 0x00) == pytest.approx(-3 * G)
    assert gyro_radps(32767, 0x00) == pytest.approx(math.radians(2000), rel=1e-4)
    assert gyro_radps(16384, 0x04) == pytest.approx(math.radians(62.5))


def test_unplugged_wrong_chip_and_failed_self_tests_are_named_faults() -> None:
    acc, gyro = FakeAcc(), FakeGyro()
    acc.dead = gyro.dead = True
    with pytest.raises(ImuError, match="all ones"):
        _imu(acc, gyro)[0].start()
    with pytest.raises(ImuError, match="not a BMI088"):
        _imu(FakeAcc(chip_id=0x1A))[0].start()
    with pytest.raises(ImuError, match=r"accelerometer self-test failed: x .* y .*"):
        _imu(FakeAcc(deflection_mg=200.0))[0].start()
    with pytest.raises(ImuError, match="gyroscope self-test failed"):
        _imu(gyro=FakeGyro(fails=True))[0].start()


def test_a_bus_that_dies_mid_run_is_caught_within_ten_samples() -> None:
    imu, acc, gyro = _imu()
    imu.start()
    acc.dead = gyro.dead = True

    def ten_samples() -> None:
        for _ in range(10):
            imu.read()

    with pytest.raises(ImuError, match="all ones"):
        ten_samples()
