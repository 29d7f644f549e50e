"""SITL physics: allocation, steady states, lag, environment statistics and sensor behaviour."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from wow_proto.vessel import REFERENCE_VESSEL as V
from wow_vessel.allocation import allocate, allocation_matrix
from wow_vessel.sim.environment import RHO_AIR, Environment, WaveField
from wow_vessel.sim.hull import Hull, Loads, initial_state
from wow_vessel.sim.scenario import SCENARIOS, Scenario, load_scenario
from wow_vessel.sim.sensors import SensorConfig
from wow_vessel.sim.world import SimVessel

STILL = Loads(np.zeros(2), np.zeros(2))
B = allocation_matrix(V)
B_PINV: np.ndarray = np.asarray(np.linalg.pinv(B), dtype=np.float64)


@given(st.lists(st.floats(min_value=-30, max_value=30), min_size=3, max_size=3))
def test_allocation_reproduces_feasible_wrenches_and_saturates_proportionally(tau: list[float]) -> None:
    wrench = np.array(tau)
    thrust = allocate(wrench, B_PINV, V.thruster_max_n)
    assert np.max(np.abs(thrust)) <= V.thruster_max_n + 1e-9
    produced = B @ thrust
    if np.max(np.abs(B_PINV @ wrench)) <= V.thruster_max_n:
        assert np.allclose(produced, wrench, atol=1e-9)
    else:  # scaled down, same direction
        assert np.allclose(np.cross(produced, wrench), 0, atol=1e-6) and produced @ wrench > 0


def test_allocation_capacity_matches_the_proto_constants() -> None:
    # Along the surge axis all four thrusters push at cos 45°; along a diagonal only two push fully.
    surge = B @ allocate(np.array([1e3, 0, 0]), B_PINV, V.thruster_max_n)
    diag = B @ allocate(np.array([1e3, 1e3, 0]), B_PINV, V.thruster_max_n)
    assert surge[0] == pytest.approx(float(V.force_capacity_n(0.0)))
    assert np.hypot(diag[0], diag[1]) == pytest.approx(float(V.force_capacity_n(math.pi / 4)))


_finite = st.floats(-50.0, 50.0, allow_nan=False)


@given(
    st.lists(_finite, min_size=10, max_size=10),
    st.lists(st.floats(-400.0, 400.0, allow_nan=False), min_size=4, max_size=4),
    st.lists(_finite, min_size=4, max_size=4),
    st.integers(2, 5),
)
def test_one_hull_and_a_fleet_follow_the_same_dynamics(
    state: list[float], cmd: list[float], load: list[float], n: int
) -> None:
    """The one-hull path (SITL's fleet of one) and the array path (a simulated fleet) are one model."""
    hull = Hull(V)
    s, c = np.array(state), np.array(cmd)
    loads = Loads(np.array(load[:2]), np.array(load[2:]))
    fleet = hull.derivative(
        np.tile(s, (n, 1)),
        np.tile(c, (n, 1)),
        Loads(*(np.tile(a, (n, 1)) for a in (loads.water_velocity_mps, loads.external_force_n))),
    )
    one = hull.derivative(s, c, loads)
    of_one = hull.derivative(
        s[None, :], c[None, :], Loads(loads.water_velocity_mps[None, :], loads.external_force_n[None, :])
    )
    assert one.shape == (10,) and of_one.shape == (1, 10)
    np.testing.assert_allclose(one, fleet[0], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(of_one[0], fleet[-1], rtol=1e-12, atol=1e-9)


def test_steady_surge_speed_balances_drag() -> None:
    hull = Hull(V)
    s = initial_state()
    cmd = np.full(4, 5.0)
    for _ in range(3000):
        s = hull.step(s, cmd, STILL, 0.01)
    force = 4 * 5.0 * math.cos(math.pi / 4)
    dl, dq = V.linear_damping_nspm, V.quadratic_damping_ns2pm2
    expected = (-dl + math.sqrt(dl * dl + 4 * dq * force)) / (2 * dq)
    assert s[3] == pytest.approx(expected, rel=1e-3)
    assert abs(s[4]) < 1e-9 and abs(s[5]) < 1e-9


def test_thrusters_lag_and_saturate() -> None:
    hull = Hull(V)
    s = initial_state()
    for _ in range(10):  # 0.1 s, one time constant
        s = hull.step(s, np.array([100.0, 10.0, 10.0, 10.0]), STILL, 0.01)
    assert s[7] == pytest.approx(10 * (1 - math.exp(-1)), rel=1e-3)
    assert s[6] == pytest.approx(V.thruster_max_n * (1 - math.exp(-1)), rel=1e-3)


def test_a_current_carries_an_idle_hull_along() -> None:
    hull = Hull(V)
    s = initial_state(heading_rad=0.7)
    drift = Loads(np.array([0.1, -0.05]), np.zeros(2))
    for _ in range(6000):
        s = hull.step(s, np.zeros(4), drift, 0.01)
    c, sn = math.cos(s[2]), math.sin(s[2])
    world = np.array([c * s[3] - sn * s[4], sn * s[3] + c * s[4]])
    assert np.allclose(world, [0.1, -0.05], atol=1e-4)


@pytest.mark.parametrize("hs", [0.05, 0.15, 0.25])
def test_wave_field_has_the_significant_height_asked_for(hs: float) -> None:
    field = WaveField(hs, 2.5, 3.3, 0.3, 0.3, np.random.default_rng(1))
    assert 4 * math.sqrt(np.sum(field.amp**2) / 2) == pytest.approx(hs, rel=1e-6)
    t = np.arange(0, 600, 0.1)
    eta = np.array([field.elevation(np.zeros(2), float(x)) for x in t])
    assert 4 * eta.std() == pytest.approx(hs, rel=0.15)


def test_wind_force_and_gust_statistics() -> None:
    sc = load_scenario("lake-moderate")
    env = Environment(sc, V, np.random.default_rng(2))
    still = Scenario.model_validate({**sc.model_dump(), "waves": {**sc.waves.model_dump(), "hs_m": 0.0}})
    calm_env = Environment(still, V, np.random.default_rng(2))
    force = calm_env.loads(np.zeros(2), np.zeros(2), 0.0).external_force_n
    expected = 0.5 * RHO_AIR * V.wind_drag_coeff * V.wind_area_m2 * 5.0**2
    assert np.hypot(*force) == pytest.approx(expected, rel=1e-6)
    gusts = []
    for _ in range(60_000):
        env.advance(0.01)
        gusts.append(env.gust)
    assert np.std(gusts) == pytest.approx(0.3 * 5.0, rel=0.25)


def test_scenarios_load_and_unknown_ones_are_refused() -> None:
    assert {load_scenario(n).name for n in SCENARIOS} == set(SCENARIOS)
    assert load_scenario("lake-moderate").waves.tp_s == 2.5
    with pytest.raises(ValueError, match="unknown scenario"):
        load_scenario("hurricane")


def test_gnss_arrives_late_noisy_and_sometimes_not_at_all() -> None:
    cfg = SensorConfig(fix_loss_per_s=0.2)
    sim = SimVessel(load_scenario("calm"), V, seed=3, sensors=cfg)
    fixes, imu = [], 0
    truth_at: dict[float, np.ndarray] = {}
    for _ in range(6000):
        r = sim.step(np.zeros(4))
        truth_at[round(sim.t_s, 2)] = np.array([sim.truth().x_m, sim.truth().y_m])
        imu += len(r.imu)
        for f in r.gnss:
            assert sim.t_s - f.t_s == pytest.approx(0.05, abs=0.011)
            fixes.append(f)
    assert imu == 6000
    assert 0.4 * 600 < len(fixes) < 600  # 10 Hz for 60 s, minus outages
    gaps = np.diff([f.t_s for f in fixes])
    assert gaps.max() > 0.5  # at least one loss of fix
    assert np.median(gaps) == pytest.approx(0.1, abs=1e-6)
    errors = np.array([f.pos_m - truth_at[round(f.t_s, 2)] for f in fixes])
    assert errors.std() == pytest.approx(0.01, rel=0.2)
