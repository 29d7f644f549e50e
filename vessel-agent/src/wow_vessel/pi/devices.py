"""Where the boat's devices are, and opening them: the kernel's device files on the Pi, or the HIL's.

Every path is taken under a device root: ``/`` on the boat, the emulator's directory in a HIL run. The
GNSS UART is opened with pyserial (a pseudo-terminal in the HIL), the PWM and PPS trees are sysfs files,
and the SPI, I²C and GPIO character devices are opened with spidev, smbus2 and gpiod. Where the HIL put a
Unix socket in place of a character device, the bus stand-in is used (``wow_vessel.pi.standin``).
A device that is not there is a ``DeviceMissingError`` naming its path: the CLI exits 78 and systemd does
not restart a boat whose wiring is wrong.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from pydantic import BaseModel, ConfigDict, Field
from wow_proto.geo import GeoPoint

from wow_vessel.clocks import SYSTEM, Clocks
from wow_vessel.drivers.battery import Battery, I2cBus, Ina226, Shunt
from wow_vessel.drivers.gnss import GnssReceiver, SerialPort
from wow_vessel.drivers.imu import Bmi088, SpiDevice
from wow_vessel.drivers.lights import PUMP_PERIOD_NS, JetPump, LightZones, SpiWriter
from wow_vessel.drivers.pps import PpsInput
from wow_vessel.drivers.pwm import Channel, SysfsPwm, Thrusters
from wow_vessel.drivers.valve import GpiodLine, GpioLine, Valve
from wow_vessel.pi.standin import StandInGpio, StandInI2c, StandInSpi, is_socket

IMU_SPI_HZ = 5_000_000
LIGHTS_SPI_HZ = 2_400_000


class DeviceMissingError(OSError):
    """A device the boat needs is not where agent.toml says."""


class DeviceMap(BaseModel):
    """The ``[devices]`` table of agent.toml; the defaults are the wiring in deploy/vessel/README.md."""

    model_config = ConfigDict(extra="forbid")

    gnss_port: str = Field(default="/dev/ttyAMA0", description="The ZED-F9P's UART")
    gnss_baud: int = Field(default=460_800, gt=0)
    gnss_uart: int = Field(default=1, ge=1, le=2, description="Which of the receiver's UARTs is wired")
    pps: str = Field(default="/sys/class/pps/pps0/assert", description="pps-gpio's edge file")
    imu_spi_bus: int = Field(default=0, ge=0, description="SPI0: accelerometer on CE0, gyroscope on CE1")
    imu_acc_cs: int = Field(default=0, ge=0)
    imu_gyro_cs: int = Field(default=1, ge=0)
    lights_spi_bus: int = Field(default=1, ge=0, description="SPI1 MOSI (GPIO 20) drives the strips")
    lights_spi_cs: int = Field(default=0, ge=0)
    battery_i2c_bus: int = Field(default=1, ge=0)
    battery_address: int = Field(default=0x40, ge=0x03, le=0x77)
    shunt_ohm: float = Field(default=0.0005, gt=0)
    pack_capacity_ah: float = Field(default=16.0, gt=0)
    esc_pwm_chip: int | str = Field(
        default="1-0041",
        description="The ESCs' PWM chip: its number, or its device name (the PCA9685 on I²C 1 at 0x41)",
    )
    esc_channels: list[int] = Field(default=[0, 1, 2, 3], min_length=4, max_length=4)
    esc_amps_at_max: float = Field(default=20.0, gt=0, description="One thruster's draw at full thrust [A]")
    pump_pwm_chip: int | str = Field(default=0, description="The SoC's own PWM (GPIO 12)")
    pump_channel: int = Field(default=0, ge=0)
    valve_gpio_chip: str = Field(
        default="/dev/gpiochip0", description="gpiochip4 on a Pi 5 before kernel 6.6.45"
    )
    valve_line: int = Field(default=26, ge=0, description="GPIO 26")


def under(root: Path, path: str) -> Path:
    return root / path.lstrip("/")


def pwm_chip(root: Path, chip: int | str) -> int:
    """A chip number as is; a device name (``1-0041``) resolved through the chips' ``device`` links, which
    stay put when the kernel numbers the chips differently from boot to boot."""
    if isinstance(chip, int):
        return chip
    base = under(root, "/sys/class/pwm")
    for d in sorted(base.glob("pwmchip*")):
        if (d / "device").resolve().name == chip:
            return int(d.name.removeprefix("pwmchip"))
    raise DeviceMissingError(f"no PWM chip whose device is {chip} under {base}")


def open_serial(root: Path, port: str, baud: int) -> SerialPort:
    import serial

    path = under(root, port)
    if not path.exists():
        raise DeviceMissingError(f"{path}: no GNSS UART (is enable_uart=1 set and the console off it?)")
    try:
        return serial.Serial(str(path), baud, timeout=0)  # type: ignore[no-any-return]
    except (OSError, serial.SerialException) as exc:
        raise DeviceMissingError(f"{path}: {exc}") from exc


def _spidev(root: Path, bus: int, cs: int, hz: int) -> Any:
    path = under(root, f"/dev/spidev{bus}.{cs}")
    if is_socket(path):
        return StandInSpi(path)
    if not path.exists():
        raise DeviceMissingError(f"{path}: no SPI device (is the SPI overlay enabled?)")
    if root != Path("/"):
        raise DeviceMissingError(f"{path}: spidev opens /dev by number; a device root needs a stand-in")
    import spidev

    dev = spidev.SpiDev()
    dev.open(bus, cs)
    dev.max_speed_hz, dev.mode = hz, 0
    return dev


def open_spi(root: Path, bus: int, cs: int, hz: int) -> SpiDevice:
    dev: SpiDevice = _spidev(root, bus, cs, hz)
    return dev


def open_spi_writer(root: Path, bus: int, cs: int, hz: int) -> SpiWriter:
    dev: SpiWriter = _spidev(root, bus, cs, hz)
    return dev


def open_i2c(root: Path, bus: int) -> I2cBus:
    path = under(root, f"/dev/i2c-{bus}")
    if is_socket(path):
        return StandInI2c(path)
    if not path.exists():
        raise DeviceMissingError(f"{path}: no I²C bus (dtparam=i2c_arm=on)")
    from smbus2 import SMBus

    return SMBus(str(path))


def open_gpio(root: Path, chip: str, line: int) -> GpioLine:
    path = under(root, chip)
    if is_socket(path):
        return StandInGpio(path, line)
    if not path.exists():
        raise DeviceMissingError(f"{path}: no GPIO chip")
    return GpiodLine(path, line)


def open_pwm(root: Path, chip: int | str, channel: int, period_ns: int | None = None) -> SysfsPwm:
    ch = Channel(pwm_chip(root, chip), channel)
    return SysfsPwm(root, ch) if period_ns is None else SysfsPwm(root, ch, period_ns)


class _Closable(Protocol):
    def close(self) -> None: ...


@dataclass
class Devices:
    """Every device of one boat, opened and started."""

    gnss: GnssReceiver
    pps: PpsInput
    imu: Bmi088
    battery: Battery
    thrusters: Thrusters
    lights: LightZones
    jet: JetPump
    valve: Valve
    transports: list[_Closable] = field(default_factory=list)
    """The open ports, buses and lines under the drivers, closed last."""

    def close(self) -> None:
        """Neutral and shut first: the actuators before anything else, each whatever the others do."""
        for stop in (self.thrusters.close, self.jet.close, self.valve.close):
            with contextlib.suppress(OSError):
                stop()
        for t in self.transports:
            with contextlib.suppress(OSError):
                t.close()


def open_devices(
    root: Path, m: DeviceMap, origin: GeoPoint, max_thrust_n: float, clocks: Clocks = SYSTEM
) -> Devices:
    """Open, identify and start every device; DeviceMissingError (or the driver's own OSError) names the
    first that is missing or wrong. The drivers that wait or stamp time read ``clocks``."""
    opened: list[Any] = []

    def keep(transport: Any) -> Any:
        opened.append(transport)
        return transport

    try:
        gnss = GnssReceiver(keep(open_serial(root, m.gnss_port, m.gnss_baud)), origin, uart=m.gnss_uart)
        gnss.configure()
        imu = Bmi088(
            keep(open_spi(root, m.imu_spi_bus, m.imu_acc_cs, IMU_SPI_HZ)),
            keep(open_spi(root, m.imu_spi_bus, m.imu_gyro_cs, IMU_SPI_HZ)),
            sleep=clocks.sleep,
        )
        imu.start()
        bus = keep(open_i2c(root, m.battery_i2c_bus))
        monitor = Ina226(bus, m.battery_address, Shunt(resistance_ohm=m.shunt_ohm))
        monitor.start()
        escs = [open_pwm(root, m.esc_pwm_chip, c) for c in m.esc_channels]
        pps = PpsInput(under(root, m.pps), realtime=clocks.realtime, monotonic=clocks.monotonic)
        lights = LightZones(keep(open_spi_writer(root, m.lights_spi_bus, m.lights_spi_cs, LIGHTS_SPI_HZ)))
        jet = JetPump(open_pwm(root, m.pump_pwm_chip, m.pump_channel, PUMP_PERIOD_NS))
        valve = Valve(keep(open_gpio(root, m.valve_gpio_chip, m.valve_line)))
    except BaseException:
        for t in opened:
            with contextlib.suppress(OSError):
                t.close()
        raise
    return Devices(
        gnss=gnss,
        pps=pps,
        imu=imu,
        battery=Battery(monitor, m.pack_capacity_ah),
        thrusters=Thrusters(escs, max_thrust_n, clock=clocks.monotonic),
        lights=lights,
        jet=jet,
        valve=valve,
        transports=opened,
    )
