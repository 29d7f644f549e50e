"""The MPC solve of the agent against cvxpy with Parameters built once (DPP) and warm-started OSQP, on the
same 40 ticks of the same plan; and the agent's whole control tick (EKF + wave compensation + MPC +
allocation, per 0.1 s) from a SITL flight; and one SITL boat's physics step, ours against the array hull.

Goal (issue 5): tick p99 ≤ 2 ms on this machine.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from wow_proto.vessel import REFERENCE_VESSEL as V
from wow_vessel.control.mpc import Mpc
from wow_vessel.sim.fleet import SimSpec
from wow_vessel.sim.fleet import run as fly
from wow_vessel.sim.hull import Hull, Loads
from wow_vessel.sim.scenario import load_scenario
from wow_vessel.sim.world import SimFleet

from bench.common import interleaved, report, report_pair
from bench.vessel_reference import CvxpyMpc, ticks

COMMAND = "uv run python -m bench vessel_tick"


def bench_mpc() -> dict[str, object]:
    inputs = ticks()
    ours, ref = Mpc(V), CvxpyMpc(Mpc(V))

    def run_ours() -> list[np.ndarray]:
        return [ours._solve(x0, xr, tr, None).wrench for x0, xr, tr in inputs]

    def run_ref() -> list[np.ndarray]:
        return [ref.solve(x0, xr, tr) for x0, xr, tr in inputs]

    t = interleaved({"ours": run_ours, "reference": run_ref})
    diff = max(float(np.max(np.abs(a - b))) for a, b in zip(run_ours(), run_ref(), strict=True))
    scale = max(float(np.max(np.abs(a))) for a in run_ref())

    return report_pair(
        "vessel_mpc_solve_per_tick",
        t["ours"].per(len(inputs)),
        t["reference"].per(len(inputs)),
        COMMAND,
        first_wrench_max_diff=f"{diff:.3g} of {scale:.3g}",
    )


def bench_tick() -> dict[str, object]:
    sim = fly(SimSpec(vessels=1, scenario="lake-moderate", duration_s=90.0))
    return report(
        "vessel_control_tick",
        sim.tick_p50_ms / 1e3,
        None,
        p99_s=round(sim.tick_p99_ms / 1e3, 5),
        goal="p99 <= 0.002 s",
        command=COMMAND,
    )


SIM_STEPS = 1000
"""Physics steps per round of the one-hull bench: 10 s of a SITL boat's water [1]."""


class _ArrayHull(Hull):
    """The reference: the hull model as a fleet simulation writes it, numpy arrays for any number of
    hulls, used for a fleet of one (as SITL stepped each boat before the one-hull path)."""

    def derivative(self, s: np.ndarray, cmd_n: np.ndarray, loads: Loads) -> np.ndarray:
        return self.fleet_derivative(s, cmd_n, loads)


def bench_sitl_physics() -> dict[str, object]:
    """One SITL boat's physics step (RK4 and the accelerometer's derivative, with the environment and the
    sensors), ours against the array hull, on the same seed and the same thrusts."""
    thrust = np.array([[40.0, -25.0, 30.0, -10.0]])

    def steps(hull: Hull) -> Callable[[], np.ndarray]:
        def go() -> np.ndarray:
            fleet = SimFleet(load_scenario("lake-moderate"), V, [(0.0, 0.0, 0.3)], seed=5)
            fleet.hull = hull
            for _ in range(SIM_STEPS):
                fleet.step(thrust)
            return fleet.state

        return go

    ours, ref = steps(Hull(V)), steps(_ArrayHull(V))
    t = interleaved({"ours": ours, "reference": ref})
    diff = float(np.max(np.abs(ours() - ref())))

    return report_pair(
        "sitl_physics_step",
        t["ours"].per(SIM_STEPS),
        t["reference"].per(SIM_STEPS),
        COMMAND,
        state_max_diff=f"{diff:.3g}",
    )


def run() -> list[dict[str, object]]:
    return [bench_mpc(), bench_tick(), bench_sitl_physics()]


if __name__ == "__main__":
    run()
