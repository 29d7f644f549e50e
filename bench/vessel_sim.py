"""SITL accuracy and scale: `wow sim` numbers, scored against ground truth over the 5-minute test show.

Accuracy: the agent as it ships against the same agent with the wave compensation switched off (a plain
MPC with a slow disturbance estimate, the straightforward design). Goals (issue 5): position RMSE ≤ 0.03 m
and heading RMSE ≤ 1.0° in lake-moderate, position RMSE ≤ 0.015 m in calm.
Scale: simulated seconds per wall second for 24 vessels on one core and 200 on two; the reference steps
each hull on its own (a fleet of one per vessel) instead of the fleet as arrays.
"""

from __future__ import annotations

import dataclasses
import statistics
import sys

from wow_vessel.sim.fleet import SimSpec
from wow_vessel.sim.fleet import run as fly

from bench.common import REPEAT, Timing, report, report_pair

COMMAND = "uv run python -m bench vessel_sim"

N_ACCURACY = 24


def accuracy(scenario: str) -> dict[str, object]:
    spec = SimSpec(vessels=N_ACCURACY, scenario=scenario)
    ours = fly(spec)
    plain = fly(dataclasses.replace(spec, wave_gain=0.0))
    return report(
        f"vessel_sim_{scenario}_{N_ACCURACY}v_5min",
        ours.pos_rmse_m,
        plain.pos_rmse_m,
        unit="position RMSE [m] (ours, reference = no wave compensation)",
        heading_rmse_deg=round(ours.heading_rmse_deg, 3),
        reference_heading_rmse_deg=round(plain.heading_rmse_deg, 3),
        max_pos_err_m=round(ours.max_pos_err_m, 4),
        min_separation_m=None if ours.min_separation_m is None else round(ours.min_separation_m, 3),
        tick_p99_ms=round(ours.tick_p99_ms, 3),
    )


def scale(vessels: int, workers: int, *, with_reference: bool, duration_s: float = 20.0) -> dict[str, object]:
    """Real-time factor over five interleaved rounds (20 s of show plus the 30 s pre-roll each)."""
    spec = SimSpec(vessels=vessels, scenario="lake-moderate", duration_s=duration_s, workers=workers)
    ours: list[float] = []
    plain: list[float] = []
    last = None
    for _ in range(REPEAT):
        last = fly(spec)
        ours.append(1.0 / last.realtime_factor)
        if with_reference:
            plain.append(1.0 / fly(dataclasses.replace(spec, vectorised=False)).realtime_factor)
    assert last is not None
    name = f"vessel_sim_scale_{vessels}v_{workers}cores"
    extra = {
        "unit": "wall seconds per simulated second (≤ 1 is real time)",
        "realtime_factor_median": round(1.0 / statistics.median(ours), 3),
        "pos_rmse_m": round(last.pos_rmse_m, 4),
    }
    if with_reference:
        return report_pair(name, Timing(tuple(ours)), Timing(tuple(plain)), COMMAND, **extra)
    return report(name, statistics.median(ours), None, spread=Timing(tuple(ours)).text(), **extra)


def run() -> list[dict[str, object]]:
    rows = [accuracy("lake-moderate"), accuracy("calm")]
    rows += [scale(24, 1, with_reference=True), scale(200, 2, with_reference=False)]
    return rows


if __name__ == "__main__":
    if sys.argv[1:] == ["scale"]:
        scale(24, 1, with_reference=True)
        scale(200, 2, with_reference=False)
    else:
        run()
