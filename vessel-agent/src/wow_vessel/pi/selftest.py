"""``wow-vessel selftest``: every device probed at the dock, one row each, and optionally a thruster blip.

Each probe opens its device on its own, so one missing part does not hide the others. The spin test
arms the ESCs at neutral, then drives one thruster at a time to SPIN_US for SPIN_S and reads the pack
current: a thruster that draws nothing has an ESC that did not arm, no power, or no motor.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from wow_proto.geo import GeoPoint

from wow_vessel.backend import DARK
from wow_vessel.drivers.battery import Ina226, Shunt, soc_from_voltage
from wow_vessel.drivers.gnss import GnssReceiver
from wow_vessel.drivers.imu import Bmi088
from wow_vessel.drivers.lights import PUMP_PERIOD_NS, LightZones
from wow_vessel.drivers.pps import PpsInput
from wow_vessel.drivers.pwm import ARM_S
from wow_vessel.drivers.valve import Valve
from wow_vessel.hardware import NEUTRAL_US
from wow_vessel.pi.devices import (
    IMU_SPI_HZ,
    LIGHTS_SPI_HZ,
    DeviceMap,
    open_gpio,
    open_i2c,
    open_pwm,
    open_serial,
    open_spi,
    open_spi_writer,
    under,
)

SPIN_US = 1600.0
SPIN_S = 1.0
MIN_SPIN_A = 0.5
"""A thruster blipped to SPIN_US must draw at least this much more than at rest [A]."""
NAMES = ("front-left", "front-right", "rear-left", "rear-right")


@dataclass(frozen=True)
class Check:
    device: str
    where: str
    ok: bool
    detail: str


def _guard(device: str, where: str, probe: Callable[[], str]) -> Check:
    try:
        return Check(device, where, True, probe())
    except (OSError, ValueError) as exc:
        return Check(device, where, False, str(exc))


def probe_gnss(root: Path, m: DeviceMap, origin: GeoPoint, wait_s: float = 3.0) -> Check:
    def run() -> str:
        rx = GnssReceiver(open_serial(root, m.gnss_port, m.gnss_baud), origin, uart=m.gnss_uart)
        rx.configure()
        deadline = time.monotonic() + wait_s
        while time.monotonic() < deadline and rx.state.pvt is None:
            rx.poll()
            time.sleep(0.05)
        pvt = rx.state.pvt
        if pvt is None:
            raise OSError(f"no NAV-PVT in {wait_s:.0f} s ({rx.framer.stats.garbage_bytes} garbage bytes)")
        fix = f"fix type {pvt.fix_type}{' ok' if pvt.fix_ok else ' not ok'}"
        return f"{fix}, {pvt.num_sv} satellites, RTK {pvt.carrier.value}, hAcc {pvt.h_acc_m * 100:.1f} cm"

    return _guard("GNSS (ZED-F9P)", m.gnss_port, run)


def probe_pps(root: Path, m: DeviceMap, wait_s: float = 2.5) -> Check:
    def run() -> str:
        pps = PpsInput(under(root, m.pps))
        deadline = time.monotonic() + wait_s
        edges: list[float] = []
        while time.monotonic() < deadline and len(edges) < 2:
            edge = pps.poll()
            if edge is not None:
                edges.append(edge)
            time.sleep(0.02)
        if len(edges) < 2:
            raise OSError(f"{len(edges)} time-pulse edges in {wait_s:.1f} s")
        return f"edges {edges[1] - edges[0]:.6f} s apart"

    return _guard("PPS", m.pps, run)


def probe_imu(root: Path, m: DeviceMap) -> Check:
    def run() -> str:
        imu = Bmi088(
            open_spi(root, m.imu_spi_bus, m.imu_acc_cs, IMU_SPI_HZ),
            open_spi(root, m.imu_spi_bus, m.imu_gyro_cs, IMU_SPI_HZ),
        )
        imu.start(self_test=True)
        r = imu.read()
        ax, ay = r.accel_xy_mps2
        accel = f"({ax:+.2f}, {ay:+.2f}, {r.accel_z_mps2:+.2f}) m/s²"
        return f"self-test passed; yaw rate {r.gyro_z_radps:+.3f} rad/s, specific force {accel}"

    return _guard("IMU (BMI088)", f"spidev{m.imu_spi_bus}.{m.imu_acc_cs}/.{m.imu_gyro_cs}", run)


def _monitor(root: Path, m: DeviceMap) -> Ina226:
    ina = Ina226(open_i2c(root, m.battery_i2c_bus), m.battery_address, Shunt(resistance_ohm=m.shunt_ohm))
    ina.start()
    return ina


def probe_battery(root: Path, m: DeviceMap) -> Check:
    def run() -> str:
        ina = _monitor(root, m)
        v = ina.voltage_v()
        return f"{v:.2f} V, {ina.current_a():+.2f} A, resting charge {soc_from_voltage(v) * 100:.0f} %"

    return _guard("battery (INA226)", f"i2c-{m.battery_i2c_bus} 0x{m.battery_address:02x}", run)


def probe_pwm(root: Path, m: DeviceMap) -> list[Check]:
    checks = []
    for name, c in zip(NAMES, m.esc_channels, strict=True):

        def esc(c: int = c) -> str:
            out = open_pwm(root, m.esc_pwm_chip, c)
            out.duty_us(NEUTRAL_US)
            out.enable(True)
            return f"400 Hz, {NEUTRAL_US:.0f} µs (neutral)"

        checks.append(_guard(f"ESC {name}", f"pwmchip {m.esc_pwm_chip} pwm{c}", esc))

    def pump() -> str:
        out = open_pwm(root, m.pump_pwm_chip, m.pump_channel, PUMP_PERIOD_NS)
        out.duty_us(0.0)
        return "20 kHz, off"

    checks.append(_guard("jet pump", f"pwmchip {m.pump_pwm_chip} pwm{m.pump_channel}", pump))
    return checks


def probe_outputs(root: Path, m: DeviceMap) -> list[Check]:
    def lights() -> str:
        LightZones(open_spi_writer(root, m.lights_spi_bus, m.lights_spi_cs, LIGHTS_SPI_HZ)).show(DARK)
        return "three zones written dark"

    def valve() -> str:
        Valve(open_gpio(root, m.valve_gpio_chip, m.valve_line))
        return f"line {m.valve_line} shut"

    return [
        _guard("lights (WS2812)", f"spidev{m.lights_spi_bus}.{m.lights_spi_cs}", lights),
        _guard("jet valve", f"{m.valve_gpio_chip} line {m.valve_line}", valve),
    ]


def spin(root: Path, m: DeviceMap, sleep: Callable[[float], None] = time.sleep) -> list[Check]:
    """Blip each thruster in turn and read the current it draws above rest."""
    try:
        ina = _monitor(root, m)
        outs = [open_pwm(root, m.esc_pwm_chip, c) for c in m.esc_channels]
    except OSError as exc:
        return [Check("spin test", "", False, f"cannot start: {exc}")]
    for out in outs:
        out.duty_us(NEUTRAL_US)
        out.enable(True)
    sleep(ARM_S)
    checks = []
    for name, out in zip(NAMES, outs, strict=True):
        rest = _mean_current(ina, sleep)
        out.duty_us(SPIN_US)
        sleep(SPIN_S / 2)
        drawn = _mean_current(ina, sleep) - rest
        out.duty_us(NEUTRAL_US)
        sleep(0.5)
        ok = drawn >= MIN_SPIN_A
        detail = f"drew {drawn:+.2f} A at {SPIN_US:.0f} µs" + (
            "" if ok else ": ESC not armed, unpowered or no motor"
        )
        checks.append(Check(f"spin {name}", "", ok, detail))
    return checks


def _mean_current(ina: Ina226, sleep: Callable[[float], None], n: int = 5) -> float:
    values = []
    for _ in range(n):
        values.append(ina.current_a())
        sleep(0.05)
    return float(np.mean(values))


def run_all(root: Path, m: DeviceMap, origin: GeoPoint) -> list[Check]:
    return [
        probe_gnss(root, m, origin),
        probe_pps(root, m),
        probe_imu(root, m),
        probe_battery(root, m),
        *probe_pwm(root, m),
        *probe_outputs(root, m),
    ]


def table(checks: list[Check]) -> str:
    w_dev = max(len(c.device) for c in checks)
    w_at = max(len(c.where) for c in checks)
    rows = [
        f"{c.device:<{w_dev}}  {c.where:<{w_at}}  {'ok  ' if c.ok else 'FAIL'}  {c.detail}" for c in checks
    ]
    return "\n".join(rows)
