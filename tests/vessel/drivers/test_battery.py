"""The INA226 driver against a register-level stand-in of the chip, and the state-of-charge counter."""

from __future__ import annotations

import errno

import pytest
from wow_vessel.drivers.battery import (
    CONFIG,
    REG_CALIBRATION,
    REG_CONFIG,
    Battery,
    BatteryError,
    ChargeCounter,
    Ina226,
    Shunt,
    soc_from_voltage,
)


class FakeIna226:
    """Registers as the datasheet lays them out; bus voltage and current set by the test."""

    def __init__(self, volts: float = 15.2, amps: float = 0.0, die: int = 0x2260) -> None:
        self.regs = {0xFE: 0x5449, 0xFF: die, 0x00: 0x4127, 0x05: 0}
        self.volts, self.amps, self.nack = volts, amps, False

    def read_i2c_block_data(self, i2c_addr: int, register: int, length: int) -> list[int]:
        if self.nack or i2c_addr != 0x40:
            raise OSError(errno.EREMOTEIO, "Remote I/O error")
        value = self.regs.get(register, 0)
        if register == 0x02:
            value = round(self.volts / 1.25e-3)
        if register == 0x04:  # meaningful only once calibrated, as on the chip
            lsb = 0.00512 / (self.regs[0x05] * 0.0005) if self.regs[0x05] else 0.0
            value = round(self.amps / lsb) & 0xFFFF if lsb else 0
        return [(value >> 8) & 0xFF, value & 0xFF]

    def write_i2c_block_data(self, i2c_addr: int, register: int, data: list[int]) -> None:
        if self.nack:
            raise OSError(errno.EREMOTEIO, "Remote I/O error")
        self.regs[register] = (data[0] << 8) | data[1]


def test_start_identifies_configures_and_calibrates_then_reads_volts_and_amps() -> None:
    chip = FakeIna226(volts=15.6, amps=-12.5)
    monitor = Ina226(chip)
    monitor.start()
    assert chip.regs[REG_CONFIG] == CONFIG and chip.regs[REG_CALIBRATION] == Shunt().calibration == 4194
    assert monitor.voltage_v() == pytest.approx(15.6, abs=1.25e-3)
    assert monitor.current_a() == pytest.approx(-12.5, abs=Shunt().current_lsb_a)


def test_another_chip_or_a_nack_is_a_named_error_and_the_last_charge_holds() -> None:
    with pytest.raises(BatteryError, match="not an INA226"):
        Ina226(FakeIna226(die=0x1234)).start()
    chip = FakeIna226(volts=15.2, amps=2.0)
    battery = Battery(Ina226(chip))
    battery.monitor.start()
    soc = battery.read(0.1)
    assert battery.healthy and soc == pytest.approx(0.5, abs=0.01)
    chip.nack = True
    assert battery.read(0.1) == soc and not battery.healthy and battery.monitor.errors == 1
    chip.nack = False
    battery.read(0.1)
    assert battery.healthy


def test_coulombs_are_counted_under_load_and_the_voltage_pulls_at_rest() -> None:
    counter = ChargeCounter(capacity_ah=16.0)
    assert counter.update(16.0, 0.0, 0.1) == pytest.approx(0.8)
    for _ in range(3600):  # 16 A for 360 s: a tenth of the pack, whatever the sagging voltage says
        counter.update(14.0, 16.0, 0.1)
    assert counter.soc == pytest.approx(0.7, abs=1e-6)
    for _ in range(6000):  # ten minutes at rest: the count moves towards the resting voltage's charge
        counter.update(15.2, 0.2, 0.1)
    assert counter.soc is not None and 0.5 < counter.soc < 0.7
    assert soc_from_voltage(11.0) == 0.0 and soc_from_voltage(17.0) == 1.0
