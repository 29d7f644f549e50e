"""Control tick of the real agent (EKF + wave compensation + MPC + allocation, for one 0.1 s period)
against a plain cvxpy MPC rebuilt every tick.

Goal (issue 5): tick p99 ≤ 2 ms on this machine; the issue measured a plain cvxpy MPC at ~74 ms median.
"""

from __future__ import annotations

import numpy as np
from wow_vessel.sim.fleet import SimSpec
from wow_vessel.sim.fleet import run as fly

from bench.common import report
from bench.vessel_reference import reference


def run() -> list[dict[str, object]]:
    sim = fly(SimSpec(vessels=1, scenario="lake-moderate", duration_s=90.0))
    ref = reference()
    return [
        report(
            "vessel_control_tick",
            sim.tick_p50_ms / 1e3,
            float(np.median(ref)),
            p99_s=round(sim.tick_p99_ms / 1e3, 5),
            goal="p99 <= 0.002 s",
        )
    ]


if __name__ == "__main__":
    run()
