"""The agent's failsafe for each device fault the backend reports, in SITL through its runtime."""

from __future__ import annotations

import numpy as np
import pytest
from wow_proto.commands import AckResult, ArmArgs, StartAtArgs
from wow_proto.telemetry import VesselFault, VesselMode
from wow_vessel.agent.core import SAFE_LIGHTS

from tests.support.shows import line_show
from tests.support.solo import Solo


def _mode(solo: Solo) -> VesselMode:
    return solo.agent.mode


def _running(solo: Solo) -> None:
    assert solo.load().result is AckResult.ACCEPTED
    solo.run(12.0)
    assert solo.agent.nav.ready
    assert solo.send(ArmArgs(content_hash=solo.show.header.content_hash)).result is AckResult.COMPLETED
    solo.start_gps = float(solo.now) + 1.0
    assert solo.send(StartAtArgs(start_gps_time_s=solo.start_gps)).result is AckResult.ACCEPTED
    solo.run(3.0)
    assert solo.agent.mode is VesselMode.RUNNING


@pytest.mark.parametrize("fault", [VesselFault.IMU_FAULT, VesselFault.THRUST_FAULT])
def test_a_blind_or_powerless_boat_stops_its_thrusters_and_shows_amber(fault: VesselFault) -> None:
    solo = Solo(line_show(duration_s=30.0))
    _running(solo)
    solo.backend.faults = frozenset({fault})
    solo.run(0.2)
    assert solo.agent.mode is VesselMode.FAULT and fault in solo.agent.faults
    out = solo.agent.actuation(0.0)
    assert not out.thrust_n.any() and not out.jet_on
    assert np.array_equal(out.lights_rgbi, SAFE_LIGHTS)
    solo.backend.faults = frozenset()  # the device answers again: the boat stays stopped until told
    solo.run(0.5)
    assert solo.agent.mode is VesselMode.FAULT and fault not in solo.agent.faults


def test_a_lost_fix_holds_and_an_unknown_charge_returns_to_shore() -> None:
    solo = Solo(line_show(duration_s=30.0))
    _running(solo)
    solo.backend.faults = frozenset({VesselFault.GNSS_NO_FIX})
    solo.run(0.2)
    assert _mode(solo) is VesselMode.HOLD
    solo.backend.faults = frozenset({VesselFault.GNSS_NO_FIX, VesselFault.BATTERY_MONITOR})
    solo.run(0.2)
    assert _mode(solo) is VesselMode.RETURNING


def test_a_show_does_not_start_on_a_float_fix_and_a_running_one_goes_on() -> None:
    solo = Solo(line_show(duration_s=30.0))
    assert solo.load().result is AckResult.ACCEPTED
    solo.run(12.0)
    solo.backend.faults = frozenset({VesselFault.GNSS_RTK_FLOAT})
    solo.run(0.2)
    assert solo.send(ArmArgs(content_hash=solo.show.header.content_hash)).result is AckResult.COMPLETED
    ack = solo.send(StartAtArgs(start_gps_time_s=float(solo.now) + 2.0))
    assert ack.result is AckResult.REJECTED and "gnss_rtk_float" in (ack.reason or "")
    solo.backend.faults = frozenset()
    solo.run(0.2)
    solo.start_gps = float(solo.now) + 1.0
    assert solo.send(StartAtArgs(start_gps_time_s=solo.start_gps)).result is AckResult.ACCEPTED
    solo.run(3.0)
    solo.backend.faults = frozenset({VesselFault.GNSS_RTK_FLOAT})
    solo.run(1.0)
    assert solo.agent.mode is VesselMode.RUNNING and VesselFault.GNSS_RTK_FLOAT in solo.agent.faults
