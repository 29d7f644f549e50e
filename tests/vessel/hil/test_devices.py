"""The production drivers against the emulated devices, each broken the way a real one breaks.

Each case runs the Pi backend's own loop (10 ms ticks) against ``HilBoat`` for a few seconds of the bench's
clock (conftest: the emulator steps while the loop sleeps) and asks what the backend reports: a named
fault, never an exception.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable

import numpy as np
import pytest
from wow_proto.telemetry import ClockStatus, VesselFault
from wow_vessel.backend import DARK, Actuation
from wow_vessel.clocks import Clocks
from wow_vessel.pi.boat import PiBoat
from wow_vessel.pi.devices import DeviceMap, DeviceMissingError, open_devices

from tests.vessel.hil.conftest import ORIGIN, Bench

MakeBench = Callable[..., Bench]
PUSH = Actuation(np.full(4, 10.0), DARK, False, 0.0)
IDLE = Actuation(np.zeros(4), DARK, False, 0.0)


def _fly(boat: PiBoat, seconds: float, out: Actuation = IDLE) -> list[float]:
    """Run the backend's loop for this many seconds of the bench's clock; returns the GNSS epochs it
    delivered [s; GPS time]."""
    epochs: list[float] = []
    for _ in range(round(seconds * 100)):
        batch = boat.poll()
        epochs += [f.t_s for f in batch.gnss]
        boat.actuate(out)
    return epochs


def test_healthy_devices_give_fixes_imu_a_synced_clock_and_no_fault(bench_factory: MakeBench) -> None:
    boat = bench_factory().boat()
    epochs = _fly(boat, 3.5)
    assert len(epochs) >= 25 and np.allclose(np.diff(epochs), 0.1, atol=1e-6)
    assert boat.clock().status is ClockStatus.SYNCED
    assert abs(float(boat.clock().gps_s) - epochs[-1]) < 0.2
    assert boat.device_faults() == frozenset()
    assert 14.0 < boat.battery_voltage_v() < 17.0 and boat.battery_soc() > 0.9


@pytest.mark.parametrize(
    ("fault", "seconds", "expected"),
    [
        ("imu-unplugged@1", 2.0, VesselFault.IMU_FAULT),
        ("fix-lost@1", 4.0, VesselFault.GNSS_NO_FIX),
        ("gnss-silent@1", 4.0, VesselFault.GNSS_NO_FIX),
        ("rtk-float@0.5", 1.5, VesselFault.GNSS_RTK_FLOAT),
        ("i2c-nack@1", 7.0, VesselFault.BATTERY_MONITOR),
    ],
)
def test_a_broken_device_is_a_named_fault_and_the_loop_goes_on(
    bench_factory: MakeBench, fault: str, seconds: float, expected: VesselFault
) -> None:
    boat = bench_factory([fault]).boat()
    _fly(boat, seconds)
    assert expected in boat.device_faults()


def test_garbled_ubx_is_counted_and_skipped_and_the_fixes_keep_coming(bench_factory: MakeBench) -> None:
    boat = bench_factory(["gnss-garbage"]).boat()
    epochs = _fly(boat, 4.0)
    stats = boat.dev.gnss.framer.stats
    assert stats.garbage_bytes > 0 and stats.bad_frames > 0
    assert len(epochs) >= 15 and all(np.diff(epochs) > 0)  # two frames in three survive, in order
    assert VesselFault.GNSS_NO_FIX not in boat.device_faults()


def test_an_esc_that_never_arms_draws_no_current_and_is_a_thrust_fault(bench_factory: MakeBench) -> None:
    healthy = bench_factory().boat()
    _fly(healthy, 6.5, PUSH)  # 3 s arming at neutral, then thrust for longer than the watch's window
    assert healthy.device_faults() == frozenset()
    broken = bench_factory(["esc-never-arms"]).boat()
    _fly(broken, 6.5, PUSH)
    assert broken.device_faults() == {VesselFault.THRUST_FAULT}


def test_thrust_after_a_jet_at_rest_is_not_a_fault(
    bench_factory: MakeBench, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The backend tells the watch when the pump runs. A boat that jets while stopped draws the pump's
    amperes at thruster rest; taken for the idle draw, they made the push after it look undrawn (the
    idle window is shortened so that the jet outlasts the rest before it)."""
    monkeypatch.setattr("wow_vessel.pi.boat.IDLE_WINDOW_S", 1.0)
    boat = bench_factory().boat()
    _fly(boat, 3.5)  # arming at neutral: the true rest
    _fly(boat, 2.5, Actuation(np.zeros(4), DARK, True, 5.0))
    _fly(boat, 3.0, Actuation(np.full(4, 4.0), DARK, False, 0.0))
    assert boat.device_faults() == frozenset()
    assert boat.watch.idle_a() < 2.0


def test_the_gps_week_rolls_over_under_a_running_loop(bench_factory: MakeBench) -> None:
    import time

    from wow_proto.timebase import gps_from_unix

    week = 604_800
    now = float(gps_from_unix(time.time()))
    shift = round(math.ceil(now / week) * week - now - 1.5)
    boat = bench_factory(week_shift_s=shift).boat()
    epochs = _fly(boat, 4.0)
    assert any(e % week < 1.0 for e in epochs) and any(e % week > week - 1.0 for e in epochs)
    assert np.allclose(np.diff(epochs), 0.1, atol=1e-6)  # no jump of a week either way
    assert boat.clock().status is ClockStatus.SYNCED


def test_a_device_that_is_not_there_is_named(
    bench_factory: MakeBench, tmp_path_factory: pytest.TempPathFactory
) -> None:
    with pytest.raises(DeviceMissingError, match="ttyAMA0"):
        open_devices(tmp_path_factory.mktemp("empty"), DeviceMap(), ORIGIN, 20.0)
    bench = bench_factory()
    with pytest.raises(DeviceMissingError, match=r"spidev3\.0"):
        open_devices(bench.root, DeviceMap(imu_spi_bus=3), ORIGIN, 20.0)


def test_a_paced_run_that_starts_late_still_stops_at_its_duration(bench_factory: MakeBench) -> None:
    """After a lag the emulator catches up in one go, but never past the simulated time it was asked for."""
    b = bench_factory()
    start_s = b.hil.t_s
    ahead_s = b.clock.now_s + 30.0  # the boat's clock is half a minute past the emulator's
    b.hil.clocks = Clocks(monotonic=lambda: ahead_s, realtime=b.clock.realtime, sleep=lambda _s: None)
    b.clock.boat = None
    b.hil.run(threading.Event(), duration_s=start_s + 0.5)
    assert start_s + 0.5 <= b.hil.t_s < start_s + 0.5 + 0.011
