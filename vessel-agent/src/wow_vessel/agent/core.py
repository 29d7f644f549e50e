"""The vessel agent: estimation, control, the show player, modes and failsafes. No I/O, no clock of its own.

Rates, as on the boat:
- every IMU sample (100 Hz): ``imu`` then ``actuation`` — the EKF moves, the wave band is cancelled;
- every fix: ``gnss``;
- 10 Hz: ``control`` — failsafes, the reference for the mode, one MPC solve;
- whenever a command arrives: ``handle``, which answers with the ack to publish.
GPS time comes in with every call that needs it; show time is derived from it and the start time only.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from wow_proto.commands import (
    Ack,
    AckResult,
    Command,
    CommandKind,
    GoToStartArgs,
    LoadShowArgs,
    ReturnToShoreArgs,
    SetParamArgs,
    StartAtArgs,
)
from wow_proto.telemetry import ClockStatus, VesselFault, VesselMode
from wow_proto.timebase import GpsSeconds, ShowSeconds, show_time
from wow_proto.vessel import VesselConstants

from wow_vessel.agent.gate import CommandGate, ReplayStore
from wow_vessel.agent.geofence import outside_by_m
from wow_vessel.agent.modes import transition
from wow_vessel.agent.navigator import Navigator
from wow_vessel.agent.player import ShowPlayer, ShowRejectedError
from wow_vessel.allocation import allocate
from wow_vessel.backend import DARK, Actuation, ClockReading, GnssFix, ImuSample
from wow_vessel.control.mpc import Mpc, MpcConfig, unwrap_near
from wow_vessel.control.reference import PoseFn, horizon_reference
from wow_vessel.control.wave import WaveCompensator, WaveConfig

F64 = npt.NDArray[np.float64]
SAFE_LIGHTS = np.array([[255, 120, 0, 60]] * 3, dtype=np.uint8)
"""Abort lights: steady dim amber on every zone, so the boat stays visible but out of the show."""
GEOFENCE_EVERY = 5
"""Control ticks between geofence checks: at 0.6 m/s a boat moves 0.3 m in that time [1]."""
LATE_START_S = 1.0
"""A start time further in the past than this is refused: the boat would join mid-show [s]."""
DEVICE_FAULTS = frozenset(
    {
        VesselFault.GNSS_NO_FIX,
        VesselFault.GNSS_RTK_FLOAT,
        VesselFault.IMU_FAULT,
        VesselFault.BATTERY_MONITOR,
        VesselFault.THRUST_FAULT,
    }
)
"""The faults the backend reports about its devices; the agent only reacts to them."""
STOPPING_FAULTS = frozenset({VesselFault.IMU_FAULT, VesselFault.THRUST_FAULT})
"""Without an IMU the estimate is blind, without thrust the MPC's commands are fiction: stop the thrusters."""
NO_START_FAULTS = frozenset({VesselFault.GNSS_NO_FIX, VesselFault.GNSS_RTK_FLOAT}) | STOPPING_FAULTS


TUNABLE = {
    "geofence.margin_m": ("geofence_margin_m", 0.0, 20.0),
    "failsafe.battery_return_soc": ("battery_return_soc", 0.05, 0.9),
}
"""Operator-tunable parameter → (AgentConfig attribute, lowest, highest value accepted)."""


@dataclass
class AgentConfig:
    vessel_id: str
    home_x_m: float = 0.0
    """Home (shore) point east [m; local ENU]."""
    home_y_m: float = 0.0
    """Home point north [m; local ENU]."""
    geofence_margin_m: float = 1.0
    """How far outside the show area counts as a breach [m]."""
    battery_return_soc: float = 0.15
    """Below this state of charge the vessel returns to shore [1]."""
    probe_force_n: float = 8.0
    """Surge/sway push while the heading is unknown, so the filter sees accelerations [N]."""
    probe_period_s: float = 2.0
    heading_rad: float | None = None
    """Known initial heading (warm restart) [rad]; None searches for it."""
    mpc: MpcConfig = field(default_factory=MpcConfig)
    wave: WaveConfig = field(default_factory=WaveConfig)

    def set_param(self, name: str, value: float | bool | str) -> str | None:
        """Apply an operator's set_param; returns why not, or None. Each parameter has the range the
        boat accepts it in: a signed command is the operator's, but a margin of 1000 m (for 1.0) would
        switch the geofence off, and a return charge of 0 the battery failsafe."""
        if name not in TUNABLE or isinstance(value, bool) or not isinstance(value, float | int):
            return f"unknown or non-numeric parameter {name!r}; tunable: {', '.join(sorted(TUNABLE))}"
        attr, lo, hi = TUNABLE[name]
        if not lo <= value <= hi:
            return f"{name} = {value:g} is outside the {lo:g}–{hi:g} the boat accepts"
        setattr(self, attr, float(value))
        return None


@dataclass
class _Plan:
    """What the controller is asked to do: a pose function over GPS time, or nothing (thrusters idle)."""

    pose: PoseFn | None
    label: str


def _station(x: float, y: float, psi: float) -> PoseFn:
    def pose(t: F64) -> tuple[F64, F64, F64]:
        return np.full_like(t, x), np.full_like(t, y), np.full_like(t, psi)

    return pose


def _straight_line(start: F64, goal: tuple[float, float], speed_mps: float, t0_s: float) -> PoseFn:
    """From start (x, y, ψ) to the goal at constant speed, then hold there; heading kept."""
    delta = np.array(goal) - start[:2]
    dist = float(np.hypot(*delta))
    unit = delta / dist if dist > 1e-9 else np.zeros(2)

    def pose(t: F64) -> tuple[F64, F64, F64]:
        s = np.clip((t - t0_s) * speed_mps, 0.0, dist)
        return start[0] + unit[0] * s, start[1] + unit[1] * s, np.full_like(t, start[2])

    return pose


def _transit(start: F64, goal: tuple[float, float, float], t0_s: float, t1_s: float) -> PoseFn:
    """From start (x, y, ψ) to goal on a straight line, min-jerk in time between t0 and t1, then hold."""
    dx, dy = goal[0] - start[0], goal[1] - start[1]
    dpsi = math.remainder(goal[2] - start[2], 2 * math.pi)

    def pose(t: F64) -> tuple[F64, F64, F64]:
        tau = np.clip((t - t0_s) / (t1_s - t0_s), 0.0, 1.0)
        s = tau**3 * (10 - 15 * tau + 6 * tau**2)
        return start[0] + dx * s, start[1] + dy * s, start[2] + dpsi * s

    return pose


class VesselAgent:
    def __init__(
        self, cfg: AgentConfig, vessel: VesselConstants, key: bytes, replay: ReplayStore | None = None
    ) -> None:
        """replay: where the command gate keeps its replay window across restarts (None: memory only)."""
        self.cfg, self.vessel = cfg, vessel
        self.gate = CommandGate(cfg.vessel_id, key, replay)
        self.nav = Navigator(heading_rad=cfg.heading_rad)
        self.mpc = Mpc(vessel, cfg.mpc)
        self.wave = self._fresh_wave()
        self.mode = VesselMode.IDLE
        self.player: ShowPlayer | None = None
        self.start_gps_s: GpsSeconds | None = None
        self.darkened = False
        self.faults: set[VesselFault] = set()
        self.fallbacks = 0
        self.estimate_restarts = 0
        """Times the navigator was restarted after a non-finite estimate."""
        self._return_speed_mps = 0.4
        self._plan = _Plan(None, "idle")
        self._held_from: VesselMode | None = None
        self._tau_plan = np.zeros(3)
        self._thrust = np.zeros(4)
        self._last_imu_t: float | None = None
        self._last_gps: GpsSeconds = GpsSeconds(0.0)
        self._pending_load: Command | None = None
        self._ticks = 0
        self._payload_now: tuple[npt.NDArray[np.uint8], bool, float] = (DARK, False, 0.0)
        """Lights and jet, refreshed every control tick (the show samples them at ≤ 10 Hz anyway)."""

    def _fresh_wave(self) -> WaveCompensator:
        return WaveCompensator(self.mpc.model, self.mpc.b_alloc, self.vessel.thruster_lag_s, self.cfg.wave)

    # ---- sensors (100 Hz / 10 Hz) ------------------------------------------------------------------
    def imu(self, s: ImuSample) -> None:
        dt = 0.01 if self._last_imu_t is None else max(s.t_s - self._last_imu_t, 1e-4)
        self._last_imu_t = s.t_s
        self.nav.imu(s)
        if self.nav.ready:
            x = self.nav.pose()
            self.wave.observe(s.accel_mps2 - self.nav.accel_bias, x[3:5], float(x[2]), dt)
        self.wave.sent(self._thrust, dt)

    def gnss(self, fix: GnssFix) -> None:
        self.nav.gnss(fix)

    def actuation(self, t_s: float) -> Actuation:
        """What to drive until the next IMU sample: the plan's wrench plus the wave correction."""
        if self.mode is VesselMode.FAULT:
            self._thrust = np.zeros(4)
        elif self._plan.pose is None or not self.nav.ready:
            self._thrust = self._probe(t_s) if self._wants_control() else np.zeros(4)
        else:
            cx, cy = self.wave.correction(float(self.nav.heading_rad), self._wave_gain())
            tau = self._tau_plan + np.array([cx, cy, 0.0])
            self._thrust = allocate(tau, self.mpc.b_pinv, self.vessel.thruster_max_n)
        if not np.all(np.isfinite(self._thrust)):  # between control ticks, before the estimate is judged
            self._thrust = np.zeros(4)
        lights, jet_on, jet_h = self._payload_now
        return Actuation(self._thrust, lights, jet_on, jet_h)

    def _wave_gain(self) -> float:
        """Waiting for the start, the hull rides the waves so the filter keeps its heading (WaveConfig)."""
        waiting = self.mode in (VesselMode.LOADED, VesselMode.ARMED)
        return self.cfg.wave.preshow_gain if waiting else self.cfg.wave.gain

    def _wants_control(self) -> bool:
        return self.mode is not VesselMode.IDLE

    def _probe(self, t_s: float) -> F64:
        """While the heading is unknown: alternate surge and sway pushes (either sign) to reveal it."""
        phase = int(t_s / self.cfg.probe_period_s) % 4
        f = self.cfg.probe_force_n
        wrench = [np.array([f, 0, 0]), np.array([0, f, 0]), np.array([-f, 0, 0]), np.array([0, -f, 0])][phase]
        return allocate(wrench, self.mpc.b_pinv, self.vessel.thruster_max_n)

    # ---- 10 Hz control -----------------------------------------------------------------------------
    def control(
        self,
        clock: ClockReading,
        battery_soc: float,
        device_faults: frozenset[VesselFault] = frozenset(),
    ) -> None:
        """One 10 Hz tick; device_faults: what the backend says of its devices now."""
        self._last_gps = clock.gps_s
        self.faults.discard(VesselFault.SOLVER_FALLBACK)
        self._check_clock(clock)
        self._check_devices(device_faults)
        self._check_estimate()
        self._check_battery(battery_soc)
        if self.mode is VesselMode.FAULT:
            self._payload_now = self._payload()
            return
        if not self.nav.ready:
            self.faults.add(VesselFault.HEADING_UNCONVERGED)
            self._payload_now = self._payload()
            return
        self.faults.discard(VesselFault.HEADING_UNCONVERGED)
        self._ticks += 1
        if self._ticks % GEOFENCE_EVERY == 0:
            self._check_geofence()
        self._advance_show(clock.gps_s)
        self._payload_now = self._payload()
        if self._plan.pose is None and self.mode is not VesselMode.IDLE:
            self._replan()
        if self._plan.pose is None:
            self._tau_plan = np.zeros(3)
            return
        self._solve(clock.gps_s)

    def _solve(self, now: GpsSeconds) -> None:
        assert self._plan.pose is not None
        x = self.nav.pose()
        cfg = self.mpc.cfg
        x_ref, tau_ref = horizon_reference(self._plan.pose, float(now), cfg.horizon, cfg.dt_s, self.mpc.model)
        x_ref[:, 2] = unwrap_near(x_ref[:, 2], float(x[2]))
        res = self.mpc.solve(x, x_ref, tau_ref, self.wave.slow_force_w)
        if res.ok:
            self._tau_plan = res.wrench
        else:
            self.fallbacks += 1
            self.faults.add(VesselFault.SOLVER_FALLBACK)
            self._tau_plan = self.mpc.b_alloc @ res.thrust_n

    def _check_clock(self, clock: ClockReading) -> None:
        if clock.status is ClockStatus.INVALID:
            if VesselFault.GPS_TIME_INVALID not in self.faults and self.mode in (
                VesselMode.RUNNING,
                VesselMode.ARMED,
            ):
                self._enter_hold()
            self.faults.add(VesselFault.GPS_TIME_INVALID)
        else:
            self.faults.discard(VesselFault.GPS_TIME_INVALID)

    def _check_devices(self, now: frozenset[VesselFault]) -> None:
        """The failsafe for each device fault as it appears (see VesselFault for which is which)."""
        new = (now & DEVICE_FAULTS) - self.faults
        self.faults = (self.faults - DEVICE_FAULTS) | (now & DEVICE_FAULTS)
        if new & STOPPING_FAULTS and self.mode is not VesselMode.IDLE:
            self.mode = VesselMode.FAULT
            self._plan = _Plan(None, "fault")
        elif VesselFault.GNSS_NO_FIX in new and self.mode in (VesselMode.RUNNING, VesselMode.ARMED):
            self._enter_hold()
        elif VesselFault.BATTERY_MONITOR in new and self.mode not in (VesselMode.IDLE, VesselMode.RETURNING):
            self._enter_return(0.4)

    def _check_estimate(self) -> None:
        """A non-finite estimate stops the thrusters (every command computed from it would be NaN) and
        restarts the navigator, so the boat can be brought home without restarting the agent. The fault
        stands until the new filter has found the heading; the mode stays ``fault`` until the operator
        returns or aborts the boat, because a boat that lost itself mid-show must not rejoin on its own."""
        if not self.nav.ready:
            return
        finite = bool(np.all(np.isfinite(self.nav.pose()))) and math.isfinite(self.nav.position_std_m)
        if finite:
            self.faults.discard(VesselFault.ESTIMATE_INVALID)
            return
        self.faults.add(VesselFault.ESTIMATE_INVALID)
        self.estimate_restarts += 1
        self.nav.restart()
        # The wave band was estimated through the diverged filter's velocities and heading.
        self.wave = self._fresh_wave()
        self._tau_plan = np.zeros(3)
        if self.mode is not VesselMode.IDLE:
            self.mode = VesselMode.FAULT
            self._plan = _Plan(None, "fault")

    def _check_battery(self, soc: float) -> None:
        low = soc < self.cfg.battery_return_soc
        if (
            low
            and VesselFault.LOW_BATTERY not in self.faults
            and self.mode
            not in (
                VesselMode.IDLE,
                VesselMode.RETURNING,
                VesselMode.FAULT,
            )
        ):
            self._enter_return(0.4)
        if low:
            self.faults.add(VesselFault.LOW_BATTERY)

    def _check_geofence(self) -> None:
        if self.player is None:
            return
        x = self.nav.pose()
        breach = outside_by_m(float(x[0]), float(x[1]), self.player.area_xy) > self.cfg.geofence_margin_m
        if breach and VesselFault.GEOFENCE not in self.faults and self.mode is VesselMode.RUNNING:
            self._enter_hold()
        if breach:
            self.faults.add(VesselFault.GEOFENCE)
        else:
            self.faults.discard(VesselFault.GEOFENCE)

    def _advance_show(self, now: GpsSeconds) -> None:
        if self.player is None or self.start_gps_s is None:
            return
        t_show = show_time(now, self.start_gps_s)
        if self.mode is VesselMode.ARMED and t_show >= 0:
            self.mode = VesselMode.RUNNING
            self._replan()
        elif self.mode is VesselMode.RUNNING and t_show > self.player.duration_s:
            self.mode = VesselMode.FINISHED
            self._replan()

    def show_time_s(self) -> ShowSeconds | None:
        if self.start_gps_s is None or self.mode not in (
            VesselMode.RUNNING,
            VesselMode.HOLD,
            VesselMode.FINISHED,
        ):
            return None
        return show_time(self._last_gps, self.start_gps_s)

    # ---- plans per mode ----------------------------------------------------------------------------
    def _replan(self) -> None:
        self._plan = self._plan_for(self.mode)

    def _plan_for(self, mode: VesselMode) -> _Plan:
        here = self.nav.pose() if self.nav.ready else None
        if mode is VesselMode.IDLE or here is None:
            return _Plan(None, "idle")
        if mode in (VesselMode.ARMED, VesselMode.RUNNING) and self.player is not None:
            return _Plan(self._show_pose(), "show")
        if mode is VesselMode.RETURNING:  # also when the heading is found only after the order to return
            return self._home_plan(here)
        if mode is VesselMode.FINISHED and self.player is not None:
            x, y, psi = self.player.pose(np.array([float(self.player.duration_s)]))
            return _Plan(_station(float(x[0]), float(y[0]), float(psi[0])), "end pose")
        return _Plan(_station(float(here[0]), float(here[1]), float(here[2])), "station")

    def _show_pose(self) -> PoseFn:
        """The show's pose over GPS time. Before the start (armed) that is the first pose: hold station."""
        player = self.player
        assert player is not None

        def pose(t_gps: F64) -> tuple[F64, F64, F64]:
            start = float(self.start_gps_s) if self.start_gps_s is not None else math.inf
            return player.pose(np.maximum(t_gps - start, 0.0))

        return pose

    def _enter_hold(self) -> None:
        self._held_from = self.mode
        self.mode = VesselMode.HOLD
        self._replan()

    def _enter_return(self, speed_mps: float) -> None:
        self.mode = VesselMode.RETURNING
        self._return_speed_mps = speed_mps
        self._replan()

    def _home_plan(self, here: F64) -> _Plan:
        home = (self.cfg.home_x_m, self.cfg.home_y_m)
        return _Plan(_straight_line(here[:3], home, self._return_speed_mps, float(self._last_gps)), "home")

    # ---- payload -----------------------------------------------------------------------------------
    def _payload(self) -> tuple[npt.NDArray[np.uint8], bool, float]:
        if self.darkened:
            return DARK, False, 0.0
        if self.mode in (VesselMode.ABORTED, VesselMode.FAULT) or VesselFault.GEOFENCE in self.faults:
            return SAFE_LIGHTS, False, 0.0
        t_show = self.show_time_s()
        if self.player is None or t_show is None or self.mode is not VesselMode.RUNNING:
            return DARK, False, 0.0
        return self.player.payload(float(t_show))

    # ---- commands ----------------------------------------------------------------------------------
    def handle(self, cmd: Command, now: GpsSeconds) -> Ack:
        """Run a command; the ack says what happened. Load-show only starts here (see ``load_show``)."""
        reason = self.gate.check(cmd, now)
        if reason is None:
            _, reason = transition(self.mode, cmd.kind)
        if reason is not None:
            return self._ack(cmd, now, AckResult.REJECTED, reason)
        result, reason = self._apply(cmd, now)
        return self._ack(cmd, now, result, reason)

    _Handler = Callable[["VesselAgent", Command, GpsSeconds], tuple[AckResult, str | None]]

    def _apply(self, cmd: Command, now: GpsSeconds) -> tuple[AckResult, str | None]:
        return _HANDLERS[cmd.kind](self, cmd, now)

    def _do_load(self, cmd: Command, now: GpsSeconds) -> tuple[AckResult, str | None]:
        self._pending_load = cmd
        return AckResult.ACCEPTED, "fetching the show"

    def load_show(
        self, raw: bytes, expected_hash: str | None, now: GpsSeconds, cmd: Command | None = None
    ) -> Ack | None:
        """Verify and take a show (bytes fetched by the runtime). Returns the completing ack for cmd."""
        slot = cmd.args.slot_id if cmd is not None and isinstance(cmd.args, LoadShowArgs) else None
        try:
            player = ShowPlayer.from_bytes(raw, slot or self.cfg.vessel_id, expected_hash)
        except ShowRejectedError as exc:
            return self._ack(cmd, now, AckResult.FAILED, str(exc)) if cmd else None
        return self.take_show(player, now, cmd)

    def take_show(self, player: ShowPlayer, now: GpsSeconds, cmd: Command | None = None) -> Ack | None:
        """Take a verified show; returns the completing ack for cmd."""
        self.player, self.start_gps_s = player, None
        self.mode = VesselMode.LOADED
        self._replan()
        self._pending_load = None
        return self._ack(cmd, now, AckResult.COMPLETED, None) if cmd else None

    def fail_load(self, cmd: Command, now: GpsSeconds, reason: str) -> Ack:
        return self._ack(cmd, now, AckResult.FAILED, reason)

    def take_pending_load(self) -> Command | None:
        cmd, self._pending_load = self._pending_load, None
        return cmd

    def _do_go_to_start(self, cmd: Command, now: GpsSeconds) -> tuple[AckResult, str | None]:
        assert isinstance(cmd.args, GoToStartArgs)
        if self.player is None or not self.nav.ready:
            return AckResult.REJECTED, "no show loaded, or no position yet"
        x, y, psi = self.player.pose(np.array([0.0]))
        goal = (float(x[0]), float(y[0]), float(psi[0]))
        depart, arrive = max(cmd.args.depart_gps_s, float(now)), cmd.args.arrive_gps_s
        if arrive <= depart:
            return AckResult.REJECTED, f"arrival {arrive:.3f} has passed (GPS now {now:.3f})"
        self._plan = _Plan(_transit(self.nav.pose()[:3], goal, depart, arrive), "to start")
        return AckResult.ACCEPTED, f"at the first pose by GPS {arrive:.3f}"

    def _do_arm(self, cmd: Command, now: GpsSeconds) -> tuple[AckResult, str | None]:
        if self.player is None or getattr(cmd.args, "content_hash", None) != self.player.content_hash:
            return AckResult.REJECTED, "armed hash does not match the loaded show"
        self.mode = VesselMode.ARMED
        self._replan()
        return AckResult.COMPLETED, None

    def _do_start(self, cmd: Command, now: GpsSeconds) -> tuple[AckResult, str | None]:
        assert isinstance(cmd.args, StartAtArgs)
        start = GpsSeconds(cmd.args.start_gps_time_s)
        if start < now - LATE_START_S:
            return AckResult.REJECTED, f"start time {start:.3f} has passed (GPS now {now:.3f})"
        if VesselFault.GPS_TIME_INVALID in self.faults:
            return AckResult.REJECTED, "GPS time is not valid"
        blocking = sorted(f.value for f in self.faults & NO_START_FAULTS)
        if blocking:
            return AckResult.REJECTED, f"not starting with {', '.join(blocking)}"
        self.start_gps_s = start
        return AckResult.ACCEPTED, f"starting at GPS {start:.3f}"

    def _do_hold(self, cmd: Command, now: GpsSeconds) -> tuple[AckResult, str | None]:
        self._enter_hold()
        return AckResult.COMPLETED, None

    def _do_resume(self, cmd: Command, now: GpsSeconds) -> tuple[AckResult, str | None]:
        if VesselFault.GPS_TIME_INVALID in self.faults:
            return AckResult.REJECTED, "GPS time is not valid"
        back = self._held_from or VesselMode.LOADED
        # The music did not stop: a resumed show rejoins at the current show time.
        if back is VesselMode.RUNNING and self.player is not None and self.start_gps_s is not None:
            self.mode = VesselMode.RUNNING
        elif back is VesselMode.RETURNING:
            self.mode = VesselMode.LOADED
            self._enter_return(0.4)
            return AckResult.COMPLETED, None
        else:
            self.mode = back
        self._replan()
        return AckResult.COMPLETED, None

    def _do_abort(self, cmd: Command, now: GpsSeconds) -> tuple[AckResult, str | None]:
        self.mode = VesselMode.ABORTED
        self._replan()
        return AckResult.COMPLETED, None

    def _do_return(self, cmd: Command, now: GpsSeconds) -> tuple[AckResult, str | None]:
        assert isinstance(cmd.args, ReturnToShoreArgs)
        self._enter_return(cmd.args.speed_mps)
        return AckResult.COMPLETED, None

    def _do_lights(self, cmd: Command, now: GpsSeconds) -> tuple[AckResult, str | None]:
        self.darkened = cmd.kind is CommandKind.LIGHTS_OFF
        (self.faults.add if self.darkened else self.faults.discard)(VesselFault.DARKENED)
        self._payload_now = self._payload()  # a darkened boat goes dark now, not at the next tick
        return AckResult.COMPLETED, None

    def _do_param(self, cmd: Command, now: GpsSeconds) -> tuple[AckResult, str | None]:
        assert isinstance(cmd.args, SetParamArgs)
        reason = self.cfg.set_param(cmd.args.name, cmd.args.value)
        return (AckResult.REJECTED, reason) if reason else (AckResult.COMPLETED, None)

    def _ack(self, cmd: Command, now: GpsSeconds, result: AckResult, reason: str | None) -> Ack:
        return Ack(
            vessel_id=self.cfg.vessel_id,
            command_seq=cmd.seq,
            nonce=cmd.nonce,
            kind=cmd.kind,
            result=result,
            reason=reason,
            gps_time_s=float(now),
            show_hash=self.player.content_hash if self.player else None,
        )


_HANDLERS: dict[CommandKind, VesselAgent._Handler] = {
    CommandKind.LOAD_SHOW: VesselAgent._do_load,
    CommandKind.GO_TO_START: VesselAgent._do_go_to_start,
    CommandKind.ARM: VesselAgent._do_arm,
    CommandKind.START_AT: VesselAgent._do_start,
    CommandKind.HOLD: VesselAgent._do_hold,
    CommandKind.RESUME: VesselAgent._do_resume,
    CommandKind.ABORT: VesselAgent._do_abort,
    CommandKind.RETURN_TO_SHORE: VesselAgent._do_return,
    CommandKind.LIGHTS_OFF: VesselAgent._do_lights,
    CommandKind.LIGHTS_ON: VesselAgent._do_lights,
    CommandKind.SET_PARAM: VesselAgent._do_param,
}
