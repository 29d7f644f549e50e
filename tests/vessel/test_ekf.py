"""The EKF against SITL ground truth: heading from nothing, accuracy, consistency, and a sane covariance."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_proto.vessel import REFERENCE_VESSEL as V
from wow_vessel.estimation.ekf import PSI, Ekf, initial_covariance, wrap
from wow_vessel.estimation.init import HeadingBank
from wow_vessel.sim.scenario import load_scenario
from wow_vessel.sim.world import SimVessel


def _thrust(t: float) -> np.ndarray:
    """Open-loop manoeuvres: drift, surge ahead, sway left while turning, then coast."""
    if t < 2.0:
        return np.zeros(4)
    if t < 8.0:
        return np.full(4, 4.0)
    if t < 14.0:
        return np.array([3.0, -2.0, -4.0, 3.5])
    return np.array([1.0, 1.0, 1.0, 1.0]) * math.sin(t / 2)


def _run(
    seconds: float, heading: float, seed: int, scenario: str = "calm"
) -> tuple[list[float], list[float], Ekf]:
    sim = SimVessel(load_scenario(scenario), V, seed=seed, heading_rad=heading, x_m=3.0, y_m=-2.0)
    bank: HeadingBank | None = HeadingBank(np.array([3.0, -2.0]))
    ekf: Ekf | None = None
    heading_err: list[float] = []
    nees: list[float] = []
    for _ in range(int(seconds * 100)):
        readings = sim.step(_thrust(sim.t_s))
        for imu in readings.imu:
            (ekf or bank).imu(imu.t_s, imu.gyro_z_radps, imu.accel_mps2)  # type: ignore[union-attr]
        for fix in readings.gnss:
            (ekf or bank).gnss(fix.t_s, fix.pos_m, fix.vel_mps, fix.pos_std_m, fix.vel_std_mps)  # type: ignore[union-attr]
        if ekf is None and bank is not None:
            ekf = bank.chosen()
            if ekf is not None:
                bank = None
        if ekf is not None:
            truth = sim.truth()
            err = np.array([ekf.x[0] - truth.x_m, ekf.x[1] - truth.y_m, wrap(ekf.x[PSI] - truth.heading_rad)])
            heading_err.append(abs(err[2]))
            nees.append(float(err @ np.linalg.inv(ekf.p[np.ix_([0, 1, 2], [0, 1, 2])]) @ err))
    assert ekf is not None, "the heading bank never chose"
    return heading_err, nees, ekf


@pytest.mark.parametrize(("heading", "seed"), [(0.3, 1), (2.5, 2), (-1.9, 3)])
def test_heading_converges_from_unknown_within_seconds_of_motion(heading: float, seed: int) -> None:
    errors, _, ekf = _run(30.0, heading, seed)
    # Chosen within the first ~10 s (motion starts at 2 s), then within 5° and inside its own 3σ.
    assert len(errors) > 2000
    assert np.degrees(np.max(errors[-1000:])) < 5.0
    assert errors[-1] <= 3 * ekf.heading_std_rad
    assert ekf.heading_std_rad < math.radians(5.0)


def test_estimates_are_consistent_with_their_covariance() -> None:
    _, nees, ekf = _run(40.0, 1.0, 7)
    tail = np.array(nees[-2000:])
    # Mean NEES of a 3-dof error should sit near 3; a consistent filter stays within a generous band.
    assert 0.3 < tail.mean() < 9.0
    assert 0.3 < ekf.stats.mean_nis < 12.0
    eig = np.linalg.eigvalsh(ekf.p)
    assert np.allclose(ekf.p, ekf.p.T)
    assert eig.min() > 0


def test_late_fixes_are_fused_at_their_epoch() -> None:
    ekf = Ekf(np.zeros(8), np.eye(8) * 0.01)
    for k in range(1, 51):
        ekf.imu(k * 0.01, 0.0, np.zeros(2))
    nis = ekf.gnss(0.45, np.array([0.1, 0.0]), np.zeros(2), 0.01, 0.02)
    assert nis is not None and ekf.t_s == pytest.approx(0.5)
    assert ekf.x[0] > 0.05
    assert ekf.gnss(-5.0, np.zeros(2), np.zeros(2), 0.01, 0.02) is None
    assert ekf.stats.stale_fixes == 1


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.floats(-0.5, 0.5), st.floats(-2, 2), st.floats(-2, 2), st.booleans(), st.floats(-0.3, 0.3)
        ),
        min_size=20,
        max_size=200,
    )
)
def test_covariance_stays_symmetric_positive_definite(
    steps: list[tuple[float, float, float, bool, float]],
) -> None:
    """Whatever the IMU and fixes say, P stays a covariance: symmetric with positive eigenvalues."""
    ekf = Ekf(np.zeros(8), initial_covariance(1.0))
    for k, (gyro, ax, ay, fix, offset) in enumerate(steps, start=1):
        t = k * 0.01
        ekf.imu(t, gyro, np.array([ax, ay]))
        if fix:
            ekf.gnss(t - 0.03, np.array([offset, -offset]), np.array([offset, offset]), 0.01, 0.02)
        assert np.allclose(ekf.p, ekf.p.T, atol=1e-12)
        assert np.linalg.eigvalsh(ekf.p).min() > 0
        assert np.all(np.isfinite(ekf.x))
