"""GPS time from PPS edges and the receiver's time, on an oscillator that runs fast."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_proto.telemetry import ClockStatus
from wow_vessel.drivers.clock import HOLDOVER_S, GpsClock

T0 = 1_450_000_000.0
"""GPS time of the first pulse [s]."""


def _drive(clock: GpsClock, ppm: float, seconds: int, offset_mono_s: float = 1000.0) -> float:
    """Edges at whole GPS seconds on a monotonic clock running ppm fast; each second's NAV-TIMEGPS
    arrives 60 ms after its pulse. Returns the monotonic time of the last edge."""
    mono = offset_mono_s
    for k in range(seconds):
        mono = offset_mono_s + k * (1 + ppm * 1e-6)
        clock.on_time(T0 + k, True, mono + 0.06)
        clock.on_pps(mono + 0.0)
    return mono


@settings(max_examples=100, deadline=None)
@given(st.floats(-100.0, 100.0), st.floats(0.0, 0.999))
def test_time_between_pulses_is_carried_by_the_measured_oscillator(ppm: float, frac: float) -> None:
    clock = GpsClock()
    last = _drive(clock, ppm, 5)
    now = last + frac * (1 + ppm * 1e-6)
    assert clock.status(now) is ClockStatus.SYNCED
    assert clock.gps_s(now) == pytest.approx(T0 + 4 + frac, abs=1e-6)


def test_the_clock_is_invalid_until_two_named_pulses_then_holds_over_then_stops() -> None:
    clock = GpsClock()
    clock.on_pps(10.0)  # a pulse before the receiver said what time it is
    assert clock.status(10.1) is ClockStatus.INVALID and clock.gps_s(10.1) is None
    last = _drive(clock, 20.0, 2)
    assert clock.status(last + 0.5) is ClockStatus.SYNCED
    assert clock.status(last + 10.0) is ClockStatus.HOLDOVER
    assert clock.gps_s(last + 10.0) == pytest.approx(T0 + 11, abs=1e-3)
    assert clock.status(last + HOLDOVER_S + 1) is ClockStatus.INVALID


def test_a_glitch_between_pulses_and_an_invalid_time_are_ignored() -> None:
    clock = GpsClock()
    last = _drive(clock, 0.0, 3)
    clock.on_pps(last + 0.3)  # not a whole second after the last edge
    assert clock.rejected_edges == 1
    assert clock.gps_s(last + 0.5) == pytest.approx(T0 + 2.5, abs=1e-6)
    clock.on_time(T0 + 999, False, last + 0.6)  # the receiver does not vouch for it: not used
    clock.on_pps(last + 1.0)
    assert clock.gps_s(last + 1.25) == pytest.approx(T0 + 3.25, abs=1e-6)
