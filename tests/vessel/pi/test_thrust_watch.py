"""ThrustWatch: thrust that is drawn is never a fault, whatever the jet pump did; undrawn thrust is."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_vessel.drivers.pwm import expected_current_a
from wow_vessel.pi.boat import THRUST_WINDOW_S, ThrustWatch

MAX_N, AMPS_AT_MAX = 20.0, 12.0
IDLE_A, PUMP_A = 1.5, 8.0
READ_S = 0.1
PUSH = np.array([10.0, -10.0, 10.0, -10.0])
"""Four thrusters at half thrust: 4 · 12 A · 0.5^1.5 ≈ 17 A expected."""


@dataclass
class Pack:
    """The watch fed at the monitor's 10 Hz by a pack that draws idle, the pump's amperes while it runs and,
    if the ESCs drive, the thrust of one reading before (the monitor lags)."""

    watch: ThrustWatch = field(default_factory=lambda: ThrustWatch(MAX_N, AMPS_AT_MAX))
    t_s: float = 0.0
    last: np.ndarray = field(default_factory=lambda: np.zeros(4))

    def play(self, segments: list[tuple[float, np.ndarray, bool]], esc_drives: bool = True) -> list[bool]:
        """(seconds, thrust [N], pumping) segments; returns the verdict after each reading."""
        verdicts = []
        for seconds, thrust, pumping in segments:
            for _ in range(round(seconds / READ_S)):
                drawn = expected_current_a(self.last, MAX_N, AMPS_AT_MAX) if esc_drives else 0.0
                amps = IDLE_A + PUMP_A * pumping + drawn
                verdicts.append(self.watch.update(self.t_s, thrust, amps, pumping))
                self.last, self.t_s = thrust, self.t_s + READ_S
        return verdicts


ARMING = (3.0, np.zeros(4), False)
"""The agent's arming hold at neutral: the first rest."""


def test_thrust_after_jetting_at_every_stop_is_not_a_fault() -> None:
    """A show whose boats only ever stop to jet: for over a minute every reading at thruster rest has the
    pump running. The idle draw must not take the pump's 8 A, or the next push reads as 17 A wanted, 9 drawn.
    """
    pack = Pack()
    assert not any(pack.play([ARMING, *[(4.0, PUSH, False), (3.0, np.zeros(4), True)] * 12]))
    assert pack.watch.idle_a() == IDLE_A


def test_an_esc_that_never_drives_is_a_fault_within_the_window() -> None:
    pack = Pack()
    verdicts = pack.play([ARMING, (3.0, PUSH, False)], esc_drives=False)
    first_s = verdicts.index(True) * READ_S
    assert 3.0 + THRUST_WINDOW_S * 0.95 <= first_s <= 3.0 + THRUST_WINDOW_S + 2 * READ_S
    assert pack.play([(1.0, np.zeros(4), False)]) == [True] * 10  # it latches


def test_the_reading_just_after_a_push_is_not_taken_for_idle() -> None:
    """The monitor still shows the push on the first reading after it: that is not the idle draw."""
    pack = Pack()
    pack.play([ARMING, (2.0, PUSH, False), (0.1, np.zeros(4), False)])
    assert pack.watch.idle_a() == IDLE_A


def test_no_verdict_before_any_rest() -> None:
    pack = Pack()
    assert not any(pack.play([(5.0, PUSH, False)], esc_drives=False))
    assert np.isnan(pack.watch.idle_a())


_thrust = st.one_of(
    st.just(np.zeros(4)),  # at rest: a boat stopped, to jet or to wait
    st.lists(st.floats(-MAX_N, MAX_N), min_size=4, max_size=4).map(np.array),
)
_segment = st.tuples(st.floats(0.1, 12.0), _thrust, st.booleans())


@settings(max_examples=150, deadline=None)
@given(st.lists(_segment, min_size=1, max_size=25))
def test_drawn_thrust_is_never_a_fault(segments: list[tuple[float, np.ndarray, bool]]) -> None:
    """The law the agent relies on not to fail safe mid-show for nothing: whatever the thrust and the pump
    do, a pack that draws what the ESCs were told (a reading late) never latches a fault."""
    assert not any(Pack().play([ARMING, *segments]))


@settings(max_examples=40, deadline=None)
@given(st.lists(_segment, max_size=10), st.floats(0.3, 1.0))
def test_undrawn_thrust_is_caught_once_the_pump_is_off(
    before: list[tuple[float, np.ndarray, bool]], level: float
) -> None:
    """Whatever came before, thrust of at least 3 A expected that draws nothing for a window is a fault."""
    pack = Pack()
    assert not any(pack.play([ARMING, *before]))
    push = np.sign(PUSH) * MAX_N * level
    assert pack.play([(THRUST_WINDOW_S + 0.3, push, False)], esc_drives=False)[-1]
