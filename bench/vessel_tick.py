"""Control tick (EKF + MPC + allocation) against a plain cvxpy MPC rebuilt every tick.

Goal (issue 5): tick p99 ≤ 2 ms on this machine; the issue measured the plain cvxpy MPC at ~74 ms median.
"""

from __future__ import annotations

import math
import time

import numpy as np
from wow_proto.vessel import REFERENCE_VESSEL as V
from wow_vessel.control.disturbance import DisturbanceObserver
from wow_vessel.control.mpc import Mpc, unwrap_near
from wow_vessel.control.reference import horizon_reference
from wow_vessel.estimation.ekf import Ekf, initial_covariance
from wow_vessel.sim.scenario import load_scenario
from wow_vessel.sim.world import SimVessel

from bench.common import report
from bench.vessel_reference import pose, reference


def ours(ticks: int = 1500) -> np.ndarray:
    sim = SimVessel(load_scenario("lake-moderate"), V, seed=1, x_m=5.0, heading_rad=math.pi / 2)
    x0 = np.zeros(9)
    x0[0], x0[2] = 5.0, math.pi / 2
    ekf = Ekf(x0, initial_covariance(0.05))
    mpc = Mpc(V)
    obs = DisturbanceObserver(mpc.model)
    durations = []
    thrust = np.zeros(4)
    for _ in range(ticks):
        readings = [sim.step(thrust) for _ in range(10)]
        t0 = time.perf_counter()
        for r in readings:
            for imu in r.imu:
                ekf.imu(imu.t_s, imu.gyro_z_radps, imu.accel_mps2)
            for fix in r.gnss:
                ekf.gnss(fix.t_s, fix.pos_m, fix.vel_mps, fix.pos_std_m, fix.vel_std_mps)
        state = ekf.x[:6].copy()
        x_ref, tau_ref = horizon_reference(pose, sim.t_s, mpc.cfg.horizon, mpc.cfg.dt_s, mpc.model)
        x_ref[:, 2] = unwrap_near(x_ref[:, 2], float(state[2]))
        force = obs.update(state, mpc.cfg.dt_s)
        res = mpc.solve(state, x_ref, tau_ref, force)
        obs.commanded(state, res.wrench)
        thrust = res.thrust_n
        durations.append(time.perf_counter() - t0)
    return np.array(durations)


def run() -> list[dict[str, object]]:
    mine = ours()
    ref = reference()
    return [
        report(
            "vessel_control_tick",
            float(np.percentile(mine, 50)),
            float(np.median(ref)),
            p99_s=round(float(np.percentile(mine, 99)), 5),
            goal="p99 <= 0.002 s",
        )
    ]


if __name__ == "__main__":
    run()
