"""One boat's devices driven by the SITL physics, in real time: the hardware-in-the-loop of the agent.

Every 10 ms of wall time: read the four ESC pulses back from the PWM tree (through an ESC model that
arms only after a second of neutral), step the simulated hull under that thrust, and present what its
sensors saw: the IMU sample in the BMI088's data registers, each GNSS epoch as NAV-TIMEGPS + NAV-PVT
bytes on the UART (after the receiver's latency; fixType 0 while the sensor model has lost the fix), a
PPS edge at every whole GPS second, and the pack's voltage and current in the INA226's registers. What the
agent writes to the UART (its CFG-VALSET, the RTCM3 corrections) is framed and counted.

GPS time here is the real one (the simulation's zero is a whole 100 ms of GPS time now), so the agent's
PPS-disciplined clock and its system clock agree, as on a boat with chrony. A GPS-week rollover is
emulated by shifting the receiver's time by whole seconds, which moves no edge.
"""

from __future__ import annotations

import logging
import math
import random
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pyrtcm import RTCMMessageError, RTCMParseError, RTCMReader, RTCMTypeError
from pyubx2 import UBXReader
from pyubx2.exceptions import UBXMessageError, UBXParseError, UBXTypeError
from wow_proto.geo import GeoPoint
from wow_proto.timebase import gps_from_unix, unix_from_gps
from wow_proto.vessel import REFERENCE_VESSEL

from wow_vessel.backend import DARK, Actuation, GnssFix
from wow_vessel.clocks import SYSTEM, Clocks
from wow_vessel.drivers.pwm import expected_current_a
from wow_vessel.hardware import NEUTRAL_US, SPAN_US
from wow_vessel.hil.registers import AccDie, GyroDie, ImuState, Ina226Model, PackState
from wow_vessel.hil.servers import StandInServer, gpio_handler, i2c_handler, spi_handler
from wow_vessel.hil.tree import Pty, build_pps, build_pwm, write_pps
from wow_vessel.hil.ubx import EpochFix, nav_pvt, nav_timegps
from wow_vessel.pi.devices import DeviceMap, under
from wow_vessel.sim.backend import SitlFleet
from wow_vessel.sim.scenario import load_scenario

log = logging.getLogger(__name__)
TICK_S = 0.01
ESC_ARM_S = 1.0
"""An emulated ESC arms after this long at neutral, as a real one does after its start-up beeps [s]."""
IDLE_A = 1.5
"""The Pi, the receiver and the LEDs at rest [A]."""
PUMP_A_AT_MAX = 8.0
FAULTS = (
    "imu-unplugged", "i2c-nack", "gnss-garbage", "gnss-silent", "fix-lost", "rtk-float", "esc-never-arms",
)  # fmt: skip


@dataclass(frozen=True)
class Fault:
    name: str
    at_s: float = 0.0
    """From this long after the start [s; wall time since the emulator started]."""

    @classmethod
    def parse(cls, text: str) -> Fault:
        name, _, at = text.partition("@")
        if name not in FAULTS:
            raise ValueError(f"unknown fault {name!r}; one of {', '.join(FAULTS)}")
        return cls(name, float(at) if at else 0.0)


class PwmReadback:
    """One PWM channel of the tree, read back. sysfs stores a write whole; a plain file is truncated first,
    so a read can land between the two and see nothing: the output then keeps its last value, as a PWM
    output does."""

    def __init__(self, channel: Path) -> None:
        self.dir = channel
        self._last = {"period": 0, "duty_cycle": 0, "enable": 0}

    def read(self, name: str) -> int:
        try:
            text = (self.dir / name).read_text().strip()
            if text:
                self._last[name] = int(text)
        except (OSError, ValueError):
            pass
        return self._last[name]

    def duty_fraction(self) -> float:
        period, duty = self.read("period"), self.read("duty_cycle")
        return float(np.clip(duty / period, 0.0, 1.0)) if period > 0 and self.read("enable") else 0.0


class Esc:
    """A bidirectional ESC on a PWM channel: off until it has seen neutral for ESC_ARM_S of wall time (an
    ESC counts real seconds, whatever the simulation's pace)."""

    def __init__(
        self, channel: Path, max_thrust_n: float, clock: Callable[[], float] = time.monotonic
    ) -> None:
        self.pwm, self.max_thrust_n, self._clock = PwmReadback(channel), max_thrust_n, clock
        self.neutral_since: float | None = None
        self.armed = False
        self.never_arms = False

    def thrust_n(self) -> float:
        period, duty, enabled = self.pwm.read("period"), self.pwm.read("duty_cycle"), self.pwm.read("enable")
        if not enabled or period <= 0:
            self.armed, self.neutral_since = False, None
            return 0.0
        pulse_us = duty / 1000.0
        if not self.armed:
            now = self._clock()
            if abs(pulse_us - NEUTRAL_US) <= 25.0:
                self.neutral_since = now if self.neutral_since is None else self.neutral_since
                self.armed = not self.never_arms and now - self.neutral_since >= ESC_ARM_S
            else:
                self.neutral_since = None
            return 0.0
        frac = float(np.clip((pulse_us - NEUTRAL_US) / SPAN_US, -1.0, 1.0))
        return frac * self.max_thrust_n


@dataclass
class UartIn:
    """What the agent wrote to the receiver, framed: UBX configuration and RTCM3 corrections."""

    buf: bytearray = field(default_factory=bytearray)
    ubx: list[str] = field(default_factory=list)
    rtcm: list[str] = field(default_factory=list)
    bad: int = 0

    def feed(self, data: bytes) -> None:
        self.buf += data
        while self.buf:
            if self.buf[:2] == b"\xb5\x62" and len(self.buf) >= 8:
                n = 8 + int.from_bytes(self.buf[4:6], "little")
                if len(self.buf) < n:
                    return
                self._ubx(bytes(self.buf[:n]))
                del self.buf[:n]
            elif self.buf[0] == 0xD3 and len(self.buf) >= 3:
                n = 6 + (((self.buf[1] & 0x03) << 8) | self.buf[2])
                if len(self.buf) < n:
                    return
                self._rtcm(bytes(self.buf[:n]))
                del self.buf[:n]
            elif bytes(self.buf[:1]) in (b"\xb5", b"\xd3") and len(self.buf) < 8:
                return
            else:
                self.bad += 1
                del self.buf[:1]

    def _ubx(self, frame: bytes) -> None:
        try:
            self.ubx.append(UBXReader.parse(frame).identity)
        except (UBXParseError, UBXMessageError, UBXTypeError):
            self.bad += 1

    def _rtcm(self, frame: bytes) -> None:
        try:
            self.rtcm.append(RTCMReader.parse(frame).identity)
        except (RTCMParseError, RTCMMessageError, RTCMTypeError):
            self.bad += 1


def _aligned_gps_zero(now_unix: Callable[[], float], sleep: Callable[[float], None]) -> float:
    """Wait for the next whole 100 ms of GPS time and return it: receiver epochs fall on that grid."""
    gps = float(gps_from_unix(now_unix()))
    zero = math.ceil(gps * 10 + 1e-6) / 10
    sleep(max(0.0, unix_from_gps(zero) - now_unix()))
    return zero


class HilBoat:
    """The emulated devices and the hull behind them. ``step`` is one 10 ms tick; ``run`` paces it."""

    def __init__(
        self,
        root: Path,
        devices: DeviceMap,
        origin: GeoPoint,
        *,
        scenario: str,
        pose: tuple[float, float, float],
        faults: list[Fault] | None = None,
        seed: int = 0,
        week_shift_s: int = 0,
        clocks: Clocks = SYSTEM,
    ) -> None:
        self.root, self.map, self.origin = root, devices, origin
        self.clocks = clocks
        self.faults = faults or []
        self.week_shift_s = week_shift_s
        self.vessel = REFERENCE_VESSEL
        self._scenario, self._pose, self._seed = scenario, pose, seed
        self.imu, self.pack = ImuState(), PackState()
        self.ina = Ina226Model(self.pack, devices.battery_address, devices.shunt_ohm)
        self.lights: bytes = b""
        self.gpio: dict[int, bool] = {}
        esc_chip, pump_chip = build_pwm(root, devices)
        pwm = under(root, "/sys/class/pwm")
        self.escs = [
            Esc(pwm / f"pwmchip{esc_chip}" / f"pwm{c}", self.vessel.thruster_max_n, clocks.monotonic)
            for c in devices.esc_channels
        ]
        self.pump = PwmReadback(pwm / f"pwmchip{pump_chip}" / f"pwm{devices.pump_channel}")
        self.pps_path = build_pps(root, devices)
        self.uart = Pty(root, devices.gnss_port)
        self.uart_in = UartIn()
        self.buses = StandInServer(self._handlers())
        self.truth: list[tuple[float, float, float, float]] = []
        """(GPS time [s], x [m; ENU], y [m; ENU], heading [rad]) at 10 Hz."""
        self.ubx_frames = self.pwm_reads = 0
        self._pps_seq = 0
        self._last_epoch_gps = -math.inf
        self._rng = random.Random(seed)
        self.fleet: SitlFleet | None = None
        self.gps_zero = 0.0
        self.t_s = 0.0
        self._mono_zero = 0.0
        """The monotonic time at which the simulation's zero is GPS time now [s]."""

    def _handlers(self) -> dict[Path, Callable]:  # type: ignore[type-arg]
        m, root = self.map, self.root
        acc, gyro = AccDie(self.imu), GyroDie(self.imu)
        return {
            under(root, f"/dev/spidev{m.imu_spi_bus}.{m.imu_acc_cs}"): spi_handler(acc.xfer2),
            under(root, f"/dev/spidev{m.imu_spi_bus}.{m.imu_gyro_cs}"): spi_handler(gyro.xfer2),
            under(root, f"/dev/spidev{m.lights_spi_bus}.{m.lights_spi_cs}"): spi_handler(
                lambda d: [0] * len(d), self._lights_in
            ),
            under(root, f"/dev/i2c-{m.battery_i2c_bus}"): i2c_handler(self.ina),
            under(root, m.valve_gpio_chip): gpio_handler(self.gpio),
        }

    def _lights_in(self, data: bytes) -> None:
        self.lights = data

    def start(self) -> None:
        self.buses.start()
        now_unix, monotonic = self.clocks.realtime, self.clocks.monotonic
        zero = _aligned_gps_zero(now_unix, self.clocks.sleep)
        # The anchor is taken here, not when run() begins: building the fleet and starting the thread
        # take tens of ms on a busy machine, and physics that starts late runs that far behind the PPS
        # edges it writes, which the agent's clock follows. An offset of 30 ms costs about a degree of
        # heading while the show spins, yet almost nothing in position.
        self._mono_zero = monotonic() - (now_unix() - unix_from_gps(zero))
        self.gps_zero = zero + self.week_shift_s
        self.fleet = SitlFleet(
            load_scenario(self._scenario),
            self.vessel,
            [self._pose],
            seed=self._seed,
            gps_epoch_s=self.gps_zero,
        )
        for esc in self.escs:
            esc.never_arms = self._active("esc-never-arms")

    def _active(self, name: str) -> bool:
        return any(f.name == name and self.t_s >= f.at_s for f in self.faults)

    @property
    def gps_s(self) -> float:
        """The receiver's GPS time now [s; GPS time]."""
        return self.gps_zero + self.t_s

    # ---- one tick ----------------------------------------------------------------------------------
    def step(self) -> None:
        assert self.fleet is not None
        thrust = np.array([esc.thrust_n() for esc in self.escs])
        self.pwm_reads += 1
        pump = self.pump.duty_fraction()
        self.fleet.backends[0].actuate(Actuation(thrust, DARK, pump > 0, pump * 6.0))
        batch = self.fleet.step()[0]
        self.t_s = self.fleet.t_s
        self.imu.unplugged = self._active("imu-unplugged")
        self.pack.nack = self._active("i2c-nack")
        if batch.imu:
            s = batch.imu[-1]
            with self.imu.lock:
                self.imu.gyro_z_radps = s.gyro_z_radps
                self.imu.accel_x_mps2, self.imu.accel_y_mps2 = float(s.accel_mps2[0]), float(s.accel_mps2[1])
        self._gnss(batch.gnss)
        self._pps()
        self._pack(thrust, pump)
        self.uart_in.feed(self.uart.read())
        if round(self.t_s * 100) % 10 == 0:
            tr = self.fleet.backends[0].truth()
            self.truth.append((self.gps_s, tr.x_m, tr.y_m, tr.heading_rad))

    def _gnss(self, fixes: list[GnssFix]) -> None:
        if self._active("gnss-silent"):
            return
        latency = 0.05
        out = []
        for f in fixes:
            self._last_epoch_gps = f.t_s
            lost = self._active("fix-lost")
            out.append(
                EpochFix(
                    f.t_s,
                    None if lost else f.pos_m,
                    None if lost else f.vel_mps,
                    f.pos_std_m,
                    f.vel_std_mps,
                    rtk_fixed=not self._active("rtk-float"),
                )
            )
        # The sensor model drops epochs while the fix is lost; a receiver still reports them, without a fix.
        while self.gps_s - latency - self._last_epoch_gps >= 0.1 + 1e-6 and math.isfinite(
            self._last_epoch_gps
        ):
            self._last_epoch_gps = round((self._last_epoch_gps + 0.1) * 10) / 10
            out.append(EpochFix(self._last_epoch_gps, None, None))
        if not math.isfinite(self._last_epoch_gps) and not fixes:
            return
        for e in sorted(out, key=lambda e: e.gps_s):
            data = nav_timegps(e.gps_s) + nav_pvt(e, self.origin)
            if self._active("gnss-garbage"):
                data = self._garble(data)
            self.uart.write(data)
            self.ubx_frames += 2

    def _garble(self, data: bytes) -> bytes:
        """Line noise: random bytes between frames, and one frame in three with a flipped payload bit."""
        noise = bytes(self._rng.randrange(256) for _ in range(self._rng.randrange(1, 40)))
        frame = bytearray(data)
        if self._rng.random() < 1 / 3:
            frame[self._rng.randrange(6, len(frame) - 2)] ^= 0x10
        return noise + bytes(frame)

    def _pps(self) -> None:
        second = math.floor(self.gps_s + 1e-9)
        if second <= math.floor(self.gps_s - TICK_S + 1e-9):
            return
        self._pps_seq += 1
        write_pps(self.pps_path, unix_from_gps(second - self.week_shift_s), self._pps_seq)

    def _pack(self, thrust: np.ndarray, pump: float) -> None:
        assert self.fleet is not None
        b = self.fleet.backends[0]
        amps = IDLE_A + expected_current_a(thrust, self.vessel.thruster_max_n, self.map.esc_amps_at_max)
        with self.pack.lock:
            self.pack.volts = b.battery_voltage_v()
            self.pack.amps = amps + PUMP_A_AT_MAX * pump

    # ---- real time ---------------------------------------------------------------------------------
    def catch_up(self, now_s: float, until_t_s: float = math.inf) -> int:
        """Step every tick that has begun by now_s [s; this boat's monotonic clock], and none from
        until_t_s [s; simulation time] on; returns how many."""
        steps = 0
        while self._mono_zero + self.t_s <= now_s + 1e-9 and self.t_s < until_t_s - 1e-9:
            self.step()
            steps += 1
        return steps

    def run(self, stop: threading.Event, duration_s: float | None = None) -> None:
        """Step at the pace of this boat's clocks until stop is set (or duration_s of simulation has
        passed)."""
        mono, sleep = self.clocks.monotonic, self.clocks.sleep
        late = 0
        until_t_s = math.inf if duration_s is None else duration_s
        while not stop.is_set() and self.t_s < until_t_s - 1e-9:
            behind = mono() - (self._mono_zero + self.t_s)
            if behind > 0.05:
                late += 1
                if late % 100 == 1:
                    log.warning("the emulator is %.0f ms behind real time", behind * 1000)
            self.catch_up(mono(), until_t_s)
            sleep(max(0.0, self._mono_zero + self.t_s - mono()))

    def close(self) -> None:
        self.buses.close()
        self.uart.close()
