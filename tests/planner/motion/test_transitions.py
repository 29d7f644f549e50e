"""LSAP transitions keep the CAPT clearance; profiles are well formed; pins are honoured."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_planner.motion.assignment import AssignmentError, assign, clearance_guarantee
from wow_planner.motion.certificate import certify
from wow_planner.motion.profiles import ProfileError, progress, trapezoid_ramp
from wow_planner.motion.trajectory import Trajectory
from wow_planner.motion.transition import LineTransition


def _spaced(rng: np.random.Generator, n: int, spacing: float, box: float) -> np.ndarray:
    """Random points at least `spacing` apart (dart throwing)."""
    pts: list[np.ndarray] = []
    while len(pts) < n:
        p = rng.uniform(-box, box, size=2)
        if all(np.hypot(*(p - q)) >= spacing for q in pts):
            pts.append(p)
    return np.array(pts)


@settings(max_examples=30, deadline=None)
@given(
    n=st.integers(min_value=2, max_value=60),
    seed=st.integers(min_value=0, max_value=10_000),
    profile=st.sampled_from(["linear", "smoothstep", "min-jerk", "trapezoid"]),
)
def test_lsap_straight_lines_keep_at_least_d_min(n: int, seed: int, profile: str) -> None:
    rng = np.random.default_rng(seed)
    spacing = 1.0
    box = spacing * math.sqrt(n) * 1.5
    start, end = _spaced(rng, n, spacing, box), _spaced(rng, n, spacing, box) + rng.uniform(-3, 3, size=2)
    a = assign(start, end, required_m=0.5)
    move = LineTransition(start, end[a.target], 20.0, profile=profile)  # type: ignore[arg-type]
    t = np.linspace(0.0, 20.0, 201)
    cert = certify(Trajectory.from_positions(t, move.sample(t)), near_m=5.0)
    assert cert.min_separation_m >= a.d_min_m - 1e-6


def test_guarantee_formula_and_warning() -> None:
    start = np.array([[0.0, 0.0], [0.7072, 0.0]])
    delta, d_min = clearance_guarantee(start, start + [0.0, 10.0])
    assert delta == pytest.approx(0.7072)
    assert d_min == pytest.approx(0.5, abs=1e-4)
    ok = assign(start, start + [0.0, 10.0], required_m=0.5)
    assert ok.guaranteed and ok.warning is None
    tight = assign(start * 0.9, start * 0.9 + [0.0, 10.0], required_m=0.5)
    assert not tight.guaranteed and "guarantee fails" in (tight.warning or "")


def test_pins_are_respected_and_conflicts_refused() -> None:
    start = np.array([[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]])
    a = assign(start, start.copy(), required_m=0.5, pins=[(0, 2)])
    assert a.target[0] == 2
    assert sorted(a.target.tolist()) == [0, 1, 2]
    assert not a.guaranteed
    with pytest.raises(AssignmentError):
        assign(start, start, 0.5, pins=[(0, 2), (1, 2)])
    with pytest.raises(AssignmentError):
        assign(start, start, 0.5, pins=[(0, 9)])


@pytest.mark.parametrize("profile", ["linear", "smoothstep", "min-jerk", "trapezoid"])
@pytest.mark.parametrize("smoothness", [0.0, 0.3, 1.0])
def test_profiles_go_from_zero_to_one_monotonically(profile: str, smoothness: float) -> None:
    tau = np.linspace(0, 1, 1001)
    s = progress(tau, profile, smoothness)  # type: ignore[arg-type]
    assert s[0] == pytest.approx(0.0) and s[-1] == pytest.approx(1.0)
    assert np.all(np.diff(s) >= -1e-12)
    if profile != "linear":
        v = np.gradient(s, tau)
        assert v[0] == pytest.approx(0.0, abs=0.05) and v[-1] == pytest.approx(0.0, abs=0.05)


def test_trapezoid_respects_its_acceleration_limit() -> None:
    ramp = trapezoid_ramp(10.0, 20.0, 0.2)
    move = LineTransition(
        np.zeros((1, 2)), np.array([[10.0, 0.0]]), 20.0, profile="trapezoid", accel_limit_mps2=0.2
    )
    t = np.linspace(0, 20, 4001)
    x = move.sample(t)[0, :, 0]
    acc = np.abs(np.diff(x, 2)) / (t[1] - t[0]) ** 2
    assert acc.max() <= 0.2 * 1.01
    assert 0 < ramp <= 0.5
    with pytest.raises(ProfileError):
        trapezoid_ramp(100.0, 10.0, 0.2)


def test_stagger_delays_later_vessels() -> None:
    start = np.array([[0.0, 0.0], [0.0, 5.0]])
    move = LineTransition(start, start + [10.0, 0.0], 10.0, stagger_s=2.0)
    x = move.sample([1.0])
    assert x[0, 0, 0] > 0 and x[1, 0, 0] == pytest.approx(0.0)
    with pytest.raises(ProfileError):
        LineTransition(start, start, 1.0, stagger_s=2.0).sample([0.0])
