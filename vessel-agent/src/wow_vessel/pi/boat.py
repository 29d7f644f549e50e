"""The agent's Backend and sensor source on a wired boat: the drivers read and written at the loop's pace.

Each poll waits for the next 10 ms tick of the monotonic clock, then reads the PPS edge, whatever the GNSS
UART holds and one IMU sample, and every tenth poll the pack monitor. GPS time is the PPS-disciplined
``GpsClock``; before it is valid, samples are stamped from the receiver's last stated time (or, before
that, the system clock) and the clock status says INVALID, which holds the show.

A device that stops answering never raises out of here: it becomes a fault the agent acts on
(``device_faults``), and the loop goes on. What counts as broken, and how fast:
- GNSS: no usable fix for GNSS_STALE_S (fix lost, a silent or garbled port); RTK not fixed;
- IMU: IMU_FAILS failed reads in a row (a bus reading 0xFF fails the id check within ten samples);
- battery: no good reading for BATTERY_STALE_S (I²C NACKs);
- thrusters: a PWM write that fails, or thrust commanded for THRUST_WINDOW_S with no current drawn
  (``ThrustWatch``: an ESC that never armed, or its power switched off).
"""

from __future__ import annotations

import logging
import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from wow_proto.telemetry import ClockStatus, VesselFault
from wow_proto.timebase import GpsSeconds, gps_from_unix

from wow_vessel.backend import Actuation, ClockReading, GnssFix, ImuSample, SensorBatch
from wow_vessel.clocks import SYSTEM, Clocks
from wow_vessel.drivers.clock import GpsClock
from wow_vessel.drivers.gnss import Carrier, GpsWeekTime
from wow_vessel.drivers.pwm import expected_current_a
from wow_vessel.hardware import NEUTRAL_US, SPAN_US
from wow_vessel.pi.devices import Devices

log = logging.getLogger(__name__)
TICK_S = 0.01
"""The IMU's output period and the loop's [s]."""
BATTERY_EVERY = 10
GNSS_STALE_S = 2.0
IMU_FAILS = 3
BATTERY_STALE_S = 5.0
THRUST_WINDOW_S = 2.0
"""How long thrust must go undrawn before it is a fault [s]."""
IDLE_WINDOW_S = 30.0
"""The idle draw (Pi, receiver, LEDs) is the least seen at rest over this long; with no rest in that
time, the last rest reading stands [s]."""
REST_A = 0.5
"""Below this expected thruster draw the thrusters are at rest [A]."""
MIN_EXPECTED_A = 3.0
"""Below this expected draw (throughout the window) the current says nothing about the thrusters [A]."""
DRAWN_FRACTION = 0.3
"""Less than this fraction of the expected current drawn: the thrust is not happening [1]."""
LATE_S = 0.05
"""A tick this late is an overrun: the schedule restarts instead of bursting to catch up [s]."""


@dataclass
class ThrustWatch:
    """Is the commanded thrust drawing current? The pack monitor is the only feedback an ESC on PWM gives.
    Latches: an ESC that did not arm does not arm later on its own.

    The thrusters' draw is the pack's current above the idle draw. The idle draw is read only at rest:
    thrusters and jet pump both off, on this reading and on the one before (the monitor's 10 Hz reading
    lags a command by up to one period). A reading taken while the pump ran would lift the idle draw by the
    pump's amperes and make healthy thrust after it look undrawn; during a show such readings can be the
    only ones for minutes, since boats stop to jet. While the pump runs, its draw counts as thrust drawn, so
    an ESC that dies then is caught once the pump stops."""

    max_thrust_n: float
    amps_at_max: float
    _idle: deque[tuple[float, float]] = field(default_factory=deque)
    _window: deque[tuple[float, float, float]] = field(default_factory=deque)
    _was_at_rest: bool = False
    fault: bool = False

    def update(self, t_s: float, thrust_n: np.ndarray, amps: float, pumping: bool = False) -> bool:
        """One pack reading [A] at t_s [s; monotonic], with the thrusts the ESCs were last told [N] and
        whether the jet pump was told to run."""
        expected = expected_current_a(thrust_n, self.max_thrust_n, self.amps_at_max)
        self._idle_reading(t_s, amps, at_rest=expected < REST_A and not pumping)
        self._window.append((t_s, expected, amps))
        while self._window and self._window[0][0] < t_s - THRUST_WINDOW_S:
            self._window.popleft()
        if self._idle and self._window[0][0] <= t_s - 0.95 * THRUST_WINDOW_S:
            # Only a window of thrust throughout: at the edges of a push the 10 Hz reading lags the command.
            least = min(w[1] for w in self._window)
            want = float(np.mean([w[1] for w in self._window]))
            drawn = float(np.mean([w[2] for w in self._window])) - self.idle_a()
            if least >= MIN_EXPECTED_A and drawn < DRAWN_FRACTION * want:
                if not self.fault:
                    log.error("thrusters: %.1f A expected, %.1f A drawn: an ESC is not driving", want, drawn)
                self.fault = True
        return self.fault

    def _idle_reading(self, t_s: float, amps: float, at_rest: bool) -> None:
        if at_rest and self._was_at_rest:
            self._idle.append((t_s, amps))
        self._was_at_rest = at_rest
        while len(self._idle) > 1 and self._idle[0][0] < t_s - IDLE_WINDOW_S:
            self._idle.popleft()

    def idle_a(self) -> float:
        """The idle draw now [A] (NaN before any reading at rest)."""
        return min((a for _, a in self._idle), default=math.nan)


class PiBoat:
    """Backend and SensorSource for AgentRuntime, over opened Devices."""

    def __init__(
        self,
        dev: Devices,
        watch: ThrustWatch,
        clocks: Clocks = SYSTEM,
    ) -> None:
        self.dev, self.watch = dev, watch
        self._mono, self._real, self._sleep = clocks.monotonic, clocks.realtime, clocks.sleep
        self.gps = GpsClock()
        start = self._mono()
        self._next_tick = start
        self._polls = 0
        self._week: GpsWeekTime | None = None
        self._last_fix = start - GNSS_STALE_S  # no fix yet is no fix
        self._imu_fails = 0
        self._battery_ok = start
        self._pwm_failed = False
        self._lights: np.ndarray | None = None
        self._jet: tuple[bool, float] | None = None
        self._pump_duty = 0.0
        """What the jet pump was last told [1; 0–1]."""
        self._last_thrust = np.zeros(4)
        self.overruns = 0
        self.failing: set[str] = set()
        """Devices whose last access failed: each is logged once when it fails and once when it is back."""

    def _failed(self, device: str, exc: OSError) -> None:
        if device not in self.failing:
            self.failing.add(device)
            log.error("%s: %s", device, exc)

    def _answered(self, device: str) -> None:
        if device in self.failing:
            self.failing.discard(device)
            log.info("%s answers again", device)

    # ---- sensor source -----------------------------------------------------------------------------
    def poll(self) -> SensorBatch:
        now = self._wait_tick()
        self._read_pps()
        fixes = self._read_gnss(now)
        imu = self._read_imu(now)
        if self._polls % BATTERY_EVERY == 0:
            self._read_battery(now)
        self._polls += 1
        return SensorBatch(imu=imu, gnss=fixes)

    def _wait_tick(self) -> float:
        self._next_tick += TICK_S
        now = self._mono()
        if now < self._next_tick:
            self._sleep(self._next_tick - now)
            now = self._mono()
        elif now > self._next_tick + LATE_S:
            self.overruns += 1
            self._next_tick = now
        return now

    def _read_pps(self) -> None:
        try:
            edge = self.dev.pps.poll()
        except OSError as exc:
            self._failed("PPS", exc)
            return
        self._answered("PPS")
        if edge is not None:
            self.gps.on_pps(edge)

    def _read_gnss(self, now: float) -> list[GnssFix]:
        try:
            fixes = self.dev.gnss.poll()
        except OSError as exc:
            self._failed("GNSS port", exc)
            return []
        self._answered("GNSS port")
        week = self.dev.gnss.state.week
        if week is not None and week is not self._week:
            self._week = week
            self.gps.on_time(week.gps_s, week.week_valid and week.tow_valid, now)
        if fixes:
            self._last_fix = now
        return fixes

    def _read_imu(self, now: float) -> list[ImuSample]:
        try:
            gyro_z, accel = self.dev.imu.planar()
        except OSError as exc:
            self._imu_fails += 1
            if self._imu_fails >= IMU_FAILS:
                self._failed("IMU", exc)
            return []
        self._imu_fails = 0
        self._answered("IMU")
        return [ImuSample(float(self._gps_at(now)), gyro_z, accel)]

    def _read_battery(self, now: float) -> None:
        self.dev.battery.read(TICK_S * BATTERY_EVERY)
        if self.dev.battery.healthy:
            self._battery_ok = now
            self.watch.update(now, self._last_thrust, self.dev.battery.amps, self._pump_duty > 0.0)

    # ---- backend -----------------------------------------------------------------------------------
    def _gps_at(self, mono: float) -> GpsSeconds:
        gps = self.gps.gps_s(mono)
        if gps is None:
            gps = self.gps.coarse_gps_s(mono)
        if gps is None:
            gps = float(gps_from_unix(self._real() - (self._mono() - mono)))
        return GpsSeconds(gps)

    def clock(self) -> ClockReading:
        now = self._mono()
        return ClockReading(self._gps_at(now), self.gps.status(now))

    def actuate(self, out: Actuation) -> None:
        try:
            pulses = self.dev.thrusters.command(np.asarray(out.thrust_n, dtype=np.float64))
            # What the ESCs were told, not what the agent asked (neutral while arming, rate-limited): the
            # current watch must compare the draw with the former.
            self._last_thrust = (pulses - NEUTRAL_US) / SPAN_US * self.dev.thrusters.max_thrust_n
        except OSError as exc:
            self._failed("ESC PWM", exc)
            self._pwm_failed = True
        self._payload(out)

    def _payload(self, out: Actuation) -> None:
        """Lights and jet change at most at 10 Hz: write them only when they change."""
        try:
            if self._lights is None or not np.array_equal(self._lights, out.lights_rgbi):
                self.dev.lights.show(out.lights_rgbi)
                self._lights = out.lights_rgbi.copy()
            jet = (out.jet_on, out.jet_height_m)
            if jet != self._jet:
                self._pump_duty = self.dev.jet.set(out.jet_on, out.jet_height_m)
                self.dev.valve.set(out.jet_on)
                self._jet = jet
        except OSError as exc:
            self._failed("lights and jet", exc)
            return
        self._answered("lights and jet")

    def battery_soc(self) -> float:
        soc = self.dev.battery.counter.soc
        return 0.0 if soc is None else soc

    def battery_voltage_v(self) -> float:
        return self.dev.battery.volts

    def rtcm(self, frame: bytes) -> None:
        try:
            self.dev.gnss.write_rtcm(frame)
        except OSError as exc:
            self._failed("GNSS port (RTCM)", exc)

    def device_faults(self) -> frozenset[VesselFault]:
        now = self._mono()
        faults = set()
        if now - self._last_fix > GNSS_STALE_S:
            faults.add(VesselFault.GNSS_NO_FIX)
        pvt = self.dev.gnss.state.pvt
        if pvt is not None and pvt.usable and pvt.carrier is not Carrier.FIXED:
            faults.add(VesselFault.GNSS_RTK_FLOAT)
        if self._imu_fails >= IMU_FAILS:
            faults.add(VesselFault.IMU_FAULT)
        if now - self._battery_ok > BATTERY_STALE_S:
            faults.add(VesselFault.BATTERY_MONITOR)
        if self._pwm_failed or self.watch.fault:
            faults.add(VesselFault.THRUST_FAULT)
        return frozenset(faults)

    def clock_status(self) -> ClockStatus:
        return self.gps.status(self._mono())

    def close(self) -> None:
        self.dev.close()
