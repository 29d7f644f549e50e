"""The agent in SITL through its runtime: the mode machine, the show on GPS time, and every failsafe."""

from __future__ import annotations

import math

import numpy as np
import pytest
from wow_proto.commands import (
    AbortArgs,
    AckResult,
    ArmArgs,
    GoToStartArgs,
    HoldArgs,
    LightsOffArgs,
    LightsOnArgs,
    LoadShowArgs,
    ResumeArgs,
    ReturnToShoreArgs,
    SetParamArgs,
    StartAtArgs,
)
from wow_proto.telemetry import ClockStatus, VesselFault, VesselMode
from wow_vessel.agent.core import SAFE_LIGHTS
from wow_vessel.backend import DARK

from tests.support.shows import line_show
from tests.support.solo import Solo


def _mode(solo: Solo) -> VesselMode:
    """The mode now (a call, so the type checker does not pin it from an earlier assert)."""
    return solo.agent.mode


def _armed(solo: Solo, lead_s: float = 3.0) -> None:
    """Load, find the heading, arm, and schedule the start lead_s from now."""
    assert solo.load().result is AckResult.ACCEPTED
    solo.run(0.2)
    assert _mode(solo) is VesselMode.LOADED
    assert solo.runtime.acks[-1].result is AckResult.COMPLETED
    solo.run(12.0)
    assert solo.agent.nav.ready, "the heading was never found"
    assert solo.send(ArmArgs(content_hash=solo.show.header.content_hash)).result is AckResult.COMPLETED
    solo.start_gps = float(solo.now) + lead_s
    assert solo.send(StartAtArgs(start_gps_time_s=solo.start_gps)).result is AckResult.ACCEPTED


def test_flies_the_show_on_gps_time_from_load_to_finish() -> None:
    solo = Solo(line_show(duration_s=20.0))
    _armed(solo)
    assert _mode(solo) is VesselMode.ARMED
    solo.run(2.5)  # before the start: holding station at the first pose, dark
    assert np.hypot(*(solo.truth_xy() - [-3.0, 0.0])) < 0.1
    assert solo.agent.actuation(0.0).lights_rgbi.max() == 0
    solo.run(1.0)
    assert _mode(solo) is VesselMode.RUNNING
    errors = []
    for _ in range(170):
        solo.run(0.1)
        errors.append(solo.error_now())
    pos, head = np.array(errors).T
    assert math.sqrt(np.mean(pos**2)) < 0.015 and math.degrees(math.sqrt(np.mean(head**2))) < 2.0
    out = solo.agent.actuation(0.0)
    assert out.lights_rgbi[0, 0] == 255 and out.jet_on and out.jet_height_m == pytest.approx(2.0)
    solo.run(3.0)
    assert _mode(solo) is VesselMode.FINISHED
    solo.run(3.0)  # holds the last pose
    assert np.hypot(*(solo.truth_xy() - [3.0, 0.0])) < 0.1


def test_waiting_armed_in_waves_the_heading_stays_settled() -> None:
    """Armed at its first pose, the hull rides the waves instead of cancelling them, so the compass-less
    filter keeps seeing its heading: held still, its uncertainty grew from 0.6° to 1.2° in 40 s."""
    solo = Solo(line_show(duration_s=20.0), scenario="lake-moderate")
    _armed(solo, lead_s=120.0)
    for _ in range(8):
        solo.run(5.0)
        assert _mode(solo) is VesselMode.ARMED
        assert math.degrees(solo.agent.nav.heading_std_rad) < 0.9
    error = math.remainder(solo.agent.nav.heading_rad - solo.backend.truth().heading_rad, 2 * math.pi)
    assert abs(error) < 3 * solo.agent.nav.heading_std_rad
    assert np.hypot(*(solo.truth_xy() - [-3.0, 0.0])) < 0.3  # still at its first pose


def test_hold_stays_put_and_resume_rejoins_the_running_show() -> None:
    solo = Solo(line_show(duration_s=30.0))
    _armed(solo, lead_s=1.0)
    solo.run(5.0)
    assert solo.send(HoldArgs()).result is AckResult.COMPLETED
    held = solo.truth_xy()
    solo.run(4.0)
    assert _mode(solo) is VesselMode.HOLD
    assert np.hypot(*(solo.truth_xy() - held)) < 0.08
    assert solo.send(ResumeArgs()).result is AckResult.COMPLETED
    assert _mode(solo) is VesselMode.RUNNING
    solo.run(6.0)  # the music kept playing: it catches up with where the show is now
    assert solo.error_now()[0] < 0.05


def test_abort_station_keeps_with_safe_lights_and_lights_off_darkens() -> None:
    solo = Solo(line_show(duration_s=30.0))
    _armed(solo, lead_s=1.0)
    solo.run(4.0)
    assert solo.send(LightsOffArgs()).result is AckResult.COMPLETED
    out = solo.agent.actuation(0.0)
    assert np.array_equal(out.lights_rgbi, DARK) and not out.jet_on
    assert _mode(solo) is VesselMode.RUNNING and VesselFault.DARKENED in solo.agent.faults
    solo.send(LightsOnArgs())
    solo.run(0.2)
    assert solo.agent.actuation(0.0).lights_rgbi[0, 0] == 255
    assert solo.send(AbortArgs()).result is AckResult.COMPLETED
    here = solo.truth_xy()
    solo.run(3.0)
    out = solo.agent.actuation(0.0)
    assert _mode(solo) is VesselMode.ABORTED
    assert np.array_equal(out.lights_rgbi, SAFE_LIGHTS) and not out.jet_on
    assert np.hypot(*(solo.truth_xy() - here)) < 0.15


def test_return_to_shore_drives_home() -> None:
    solo = Solo(line_show(duration_s=30.0), home=(-3.0, -6.0))
    _armed(solo, lead_s=1.0)
    solo.run(3.0)
    assert solo.send(ReturnToShoreArgs(speed_mps=0.5)).result is AckResult.COMPLETED
    solo.run(25.0)
    assert _mode(solo) is VesselMode.RETURNING
    assert np.hypot(*(solo.truth_xy() - [-3.0, -6.0])) < 0.1


def test_geofence_breach_holds_and_reports() -> None:
    solo = Solo(line_show(duration_s=30.0, speed_mps=0.5, area_half_m=4.0))
    _armed(solo, lead_s=1.0)
    solo.run(10.0)  # the show path leaves the 8 m square (plus 1 m margin) at x = 5 m, after 16 s
    assert _mode(solo) is VesselMode.RUNNING
    solo.run(10.0)
    assert _mode(solo) is VesselMode.HOLD
    assert VesselFault.GEOFENCE in solo.agent.faults
    assert np.array_equal(solo.agent.actuation(0.0).lights_rgbi, SAFE_LIGHTS)
    assert solo.truth_xy()[0] < 5.3


def test_invalid_gps_time_holds_and_refuses_to_resume_until_valid() -> None:
    solo = Solo(line_show(duration_s=30.0))
    _armed(solo, lead_s=1.0)
    solo.run(4.0)
    solo.backend.clock_status = ClockStatus.INVALID
    solo.run(0.3)
    assert _mode(solo) is VesselMode.HOLD and VesselFault.GPS_TIME_INVALID in solo.agent.faults
    assert solo.send(ResumeArgs()).result is AckResult.REJECTED
    solo.backend.clock_status = ClockStatus.SYNCED
    solo.run(0.3)
    assert VesselFault.GPS_TIME_INVALID not in solo.agent.faults
    assert solo.send(ResumeArgs()).result is AckResult.COMPLETED


def test_low_battery_returns_to_shore() -> None:
    solo = Solo(line_show(duration_s=30.0), home=(-3.0, -5.0))
    _armed(solo, lead_s=1.0)
    solo.run(3.0)
    solo.backend.battery.soc = 0.1
    solo.run(0.3)
    assert _mode(solo) is VesselMode.RETURNING and VesselFault.LOW_BATTERY in solo.agent.faults
    solo.run(20.0)
    assert np.hypot(*(solo.truth_xy() - [-3.0, -5.0])) < 0.1


def test_solver_failure_keeps_the_previous_command_clamped_and_reports() -> None:
    solo = Solo(line_show(duration_s=30.0))
    _armed(solo, lead_s=1.0)
    solo.run(3.0)
    solo.agent.mpc.solver.update_settings(max_iter=1)
    solo.run(0.25)
    assert VesselFault.SOLVER_FALLBACK in solo.agent.faults and solo.agent.fallbacks >= 2
    assert np.max(np.abs(solo.agent.actuation(0.0).thrust_n)) <= 20.0
    solo.agent.mpc.solver.update_settings(max_iter=400)
    solo.run(0.25)
    assert VesselFault.SOLVER_FALLBACK not in solo.agent.faults


def test_refuses_commands_out_of_order_and_bad_shows() -> None:
    raw = line_show(duration_s=10.0)
    solo = Solo(raw)
    assert solo.send(ArmArgs(content_hash="0" * 64)).result is AckResult.REJECTED  # idle: nothing to arm
    solo.raw = raw[:-20] + b"garbage-garbage-garb"
    solo.load()
    solo.run(0.2)
    assert solo.runtime.acks[-1].result is AckResult.FAILED and _mode(solo) is VesselMode.IDLE
    solo.raw = raw
    solo.load()
    solo.run(0.2)
    assert _mode(solo) is VesselMode.LOADED
    assert solo.send(ArmArgs(content_hash="0" * 64)).result is AckResult.REJECTED
    assert solo.send(StartAtArgs(start_gps_time_s=float(solo.now) + 5)).result is AckResult.REJECTED
    solo.run(12.0)
    solo.send(ArmArgs(content_hash=solo.show.header.content_hash))
    late = solo.send(StartAtArgs(start_gps_time_s=float(solo.now) - 5))
    assert late.result is AckResult.REJECTED and "passed" in (late.reason or "")
    assert solo.send(SetParamArgs(name="geofence.margin_m", value=2.0)).result is AckResult.COMPLETED
    assert solo.agent.cfg.geofence_margin_m == 2.0
    assert solo.send(SetParamArgs(name="motor.kill", value=1.0)).result is AckResult.REJECTED
    # A signed command still cannot switch a failsafe off: 1000 m for 1.0, a return charge of nothing.
    for name, value in (
        ("geofence.margin_m", 1000.0),
        ("geofence.margin_m", -1.0),
        ("failsafe.battery_return_soc", 0.0),
    ):
        refused = solo.send(SetParamArgs(name=name, value=value))
        assert refused.result is AckResult.REJECTED and "outside" in (refused.reason or ""), refused
    assert solo.agent.cfg.geofence_margin_m == 2.0 and solo.agent.cfg.battery_return_soc == 0.15


def test_the_players_spline_is_the_shows_own_curve() -> None:
    from wow_proto.show_sampler import Show
    from wow_vessel.agent.player import ShowPlayer
    from wow_vessel.sim import testshow

    raw = testshow.build(3)
    player = ShowPlayer.from_bytes(raw, "vessel-02")
    show = Show.from_bytes(raw)
    t = np.linspace(-5.0, 305.0, 2001)
    m = show.motion_at("vessel-02", t)
    x, y, psi = player.pose(t)
    assert np.allclose(x, m["x_m"], atol=1e-9) and np.allclose(y, m["y_m"], atol=1e-9)
    assert np.allclose(psi, m["heading_rad"], atol=1e-9)


def test_go_to_start_drives_to_the_first_pose_on_time_and_a_slot_picks_the_track() -> None:
    solo = Solo(line_show(n=2, duration_s=20.0), start=(-8.0, -6.0, 1.0))
    show = solo.show
    h = show.header.content_hash
    load = LoadShowArgs(
        show_id=show.header.show_id, content_hash=h, url="http://shore/show", slot_id="vessel-02"
    )
    assert solo.send(load).result is AckResult.ACCEPTED
    solo.run(12.0)  # fetched, verified, heading found
    assert solo.agent.nav.ready and solo.agent.player is not None
    assert solo.agent.player.vessel_id == "vessel-02"  # flies the slot it was given, not its own id
    first = show.state_at("vessel-02", 0.0)
    depart = float(solo.now) + 1.0
    here = solo.truth_xy()
    ack = solo.send(GoToStartArgs(depart_gps_s=depart, arrive_gps_s=depart + 40.0))
    assert ack.result is AckResult.ACCEPTED
    solo.run(0.9)
    assert np.hypot(*(solo.truth_xy() - here)) < 0.2  # still waiting for the departure
    solo.run(20.0)
    midway = float(np.hypot(*(solo.truth_xy() - [first.x_m, first.y_m])))
    assert 2.0 < midway < 12.0  # on its way, not there in one leap
    solo.run(22.0)
    assert np.hypot(*(solo.truth_xy() - [first.x_m, first.y_m])) < 0.15
    late = solo.send(GoToStartArgs(depart_gps_s=depart - 100, arrive_gps_s=depart - 50))
    assert late.result is AckResult.REJECTED


def test_a_non_finite_estimate_stops_the_thrusters_and_the_operator_can_still_bring_the_boat_home() -> None:
    """A diverged filter: every command computed from it would be NaN, and a NaN thrust is no command. The
    vessel stops, says why, restarts its navigator and does not rejoin the show on its own; the operator's
    return to shore then finds the heading again and drives home, with no restart of the agent."""
    solo = Solo(line_show(duration_s=40.0), home=(-3.0, -6.0))
    _armed(solo)
    solo.run(5.0)
    assert _mode(solo) is VesselMode.RUNNING
    ekf = solo.agent.nav.ekf
    assert ekf is not None
    ekf.x[:] = np.nan
    solo.run(0.2)
    assert _mode(solo) is VesselMode.FAULT and VesselFault.ESTIMATE_INVALID in solo.agent.faults
    assert solo.agent.estimate_restarts == 1 and solo.agent.nav.ekf is not ekf
    for _ in range(20):
        solo.run(0.5)
        assert _mode(solo) is VesselMode.FAULT and not np.any(solo.agent.actuation(float(solo.now)).thrust_n)
    assert solo.send(ReturnToShoreArgs(speed_mps=0.5)).result is AckResult.COMPLETED
    solo.run(15.0)
    assert solo.agent.nav.ready and VesselFault.ESTIMATE_INVALID not in solo.agent.faults
    solo.run(25.0)
    assert _mode(solo) is VesselMode.RETURNING
    assert np.hypot(*(solo.truth_xy() - [-3.0, -6.0])) < 0.15
    assert solo.agent.estimate_restarts == 1


def test_a_return_ordered_before_the_heading_is_found_drives_home_once_it_is() -> None:
    solo = Solo(line_show(duration_s=30.0), home=(-3.0, -6.0))
    assert solo.load().result is AckResult.ACCEPTED
    solo.run(0.2)
    assert not solo.agent.nav.ready
    assert solo.send(ReturnToShoreArgs(speed_mps=0.5)).result is AckResult.COMPLETED
    solo.run(40.0)
    assert _mode(solo) is VesselMode.RETURNING and solo.agent.nav.ready
    assert np.hypot(*(solo.truth_xy() - [-3.0, -6.0])) < 0.15
