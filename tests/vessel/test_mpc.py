"""MPC plus wave compensation on the SITL hull (true state fed back, to isolate the controller): a step
and a moving circle, in calm water and in lake-moderate waves."""

from __future__ import annotations

import math

import numpy as np
from wow_proto.vessel import REFERENCE_VESSEL as V
from wow_vessel.allocation import allocate
from wow_vessel.control.mpc import Mpc, unwrap_near
from wow_vessel.control.reference import PoseFn, horizon_reference
from wow_vessel.control.wave import WaveCompensator
from wow_vessel.sim.scenario import load_scenario
from wow_vessel.sim.world import SimVessel


def _fly(
    pose: PoseFn, seconds: float, scenario: str = "calm", x0: tuple[float, float, float] = (0, 0, 0)
) -> dict[str, float]:
    sim = SimVessel(load_scenario(scenario), V, seed=5, x_m=x0[0], y_m=x0[1], heading_rad=x0[2])
    mpc = Mpc(V)
    cfg = mpc.cfg
    wave = WaveCompensator(mpc.model, mpc.b_alloc, V.thruster_lag_s)
    tau = np.zeros(3)
    pos_err, head_err, fails = [], [], 0
    for tick in range(int(seconds / cfg.dt_s)):
        tr = sim.truth()
        state = np.array([tr.x_m, tr.y_m, tr.heading_rad, tr.surge_mps, tr.sway_mps, tr.yaw_rate_radps])
        x_ref, tau_ref = horizon_reference(pose, sim.t_s, cfg.horizon, cfg.dt_s, mpc.model)
        x_ref[:, 2] = unwrap_near(x_ref[:, 2], tr.heading_rad)
        res = mpc.solve(state, x_ref, tau_ref, wave.slow_force_w)
        fails += not res.ok
        tau = res.wrench
        for _ in range(round(cfg.dt_s * 100)):
            tr = sim.truth()
            cx, cy = wave.correction(tr.heading_rad)
            thrust = allocate(tau + np.array([cx, cy, 0.0]), mpc.b_pinv, V.thruster_max_n)
            batch = sim.step(thrust)
            wave.sent(thrust, 0.01)
            tr = sim.truth()
            accel = batch.imu[0].accel_mps2 - sim.fleet.sensors.accel_bias[0]  # true bias: isolate the MPC
            wave.observe(accel, np.array([tr.surge_mps, tr.sway_mps]), tr.heading_rad, 0.01)
        if tick * cfg.dt_s > seconds / 3:  # score after the transient
            tr = sim.truth()
            rx, ry, rpsi = pose(np.array([sim.t_s]))
            pos_err.append(math.hypot(tr.x_m - rx[0], tr.y_m - ry[0]))
            head_err.append(abs(math.remainder(tr.heading_rad - rpsi[0], 2 * math.pi)))
    return {
        "pos_rmse": float(np.sqrt(np.mean(np.square(pos_err)))),
        "head_rmse_deg": math.degrees(float(np.sqrt(np.mean(np.square(head_err))))),
        "fails": fails,
    }


def test_step_to_a_new_station() -> None:
    def pose(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return np.full_like(t, 1.0), np.full_like(t, 0.5), np.full_like(t, 0.4)

    out = _fly(pose, 30.0)
    assert out["fails"] == 0
    assert out["pos_rmse"] < 0.02 and out["head_rmse_deg"] < 0.5, out


def test_tracks_a_moving_circle_holding_heading() -> None:
    radius, speed = 5.0, 0.4

    def pose(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        a = speed / radius * t
        return radius * np.cos(a), radius * np.sin(a), np.full_like(t, math.pi / 2)

    out = _fly(pose, 60.0, x0=(radius, 0.0, math.pi / 2))
    assert out["fails"] == 0
    assert out["pos_rmse"] < 0.02 and out["head_rmse_deg"] < 0.5, out


def test_holds_a_moving_circle_in_lake_moderate_waves() -> None:
    radius, speed = 5.0, 0.5

    def pose(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        a = speed / radius * t
        return radius * np.cos(a), radius * np.sin(a), np.full_like(t, math.pi / 2)

    out = _fly(pose, 60.0, scenario="lake-moderate", x0=(radius, 0.0, math.pi / 2))
    assert out["fails"] == 0
    # The wave band is cancelled at 100 Hz: well inside the 3 cm the issue asks of the whole agent.
    assert out["pos_rmse"] < 0.03 and out["head_rmse_deg"] < 0.5, out
