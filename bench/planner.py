"""Motion-engine benchmarks: the antipodal swap, LSAP + validation at 1000 vessels, whole-show validation.

Each figure runs the straightforward reference and ours in the same run and prints the ratio.
Goals: swap N=24 ≤ 0.5 s, N=100 ≤ 3 s, N=500 ≤ 60 s (verified); LSAP + validation of 1000 vessels ≤ 1 s;
validation of a 24-vessel, 5-minute show ≤ 100 ms.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable

import numpy as np
import numpy.typing as npt
from wow_planner.motion.assignment import assign
from wow_planner.motion.certificate import certify
from wow_planner.motion.formation import sample_formation
from wow_planner.motion.limits import Limits
from wow_planner.motion.scp.config import ScpConfig
from wow_planner.motion.scp.solve import plan_transition
from wow_planner.motion.swap import antipodal_swap
from wow_planner.motion.trajectory import Trajectory
from wow_planner.motion.transition import LineTransition
from wow_planner.motion.validate import ClipSpan, validate
from wow_proto.clips import CircleShape, GridShape, MotionParams
from wow_proto.ids import vessel_ids

from bench.common import interleaved, report, report_pair
from bench.validation_reference import reference_validate

F64 = npt.NDArray[np.float64]
AREA = np.array([[-500.0, -500.0], [500.0, -500.0], [500.0, 500.0], [-500.0, 500.0]])
LIM = Limits(0.8, 1.0, 1.0, 0.75, AREA, 1.0)
COMMAND = "uv run python -m bench planner"


def _swap(n: int) -> tuple[float, dict[str, object]]:
    sc = antipodal_swap(n)
    res = plan_transition(sc.start_m, sc.end_m, sc.duration_s, ScpConfig())
    c = res.certificate
    return res.elapsed_s, {
        "verified": res.verified,
        "min_sep_m": round(c.min_separation_m, 3),
        "max_speed_mps": round(c.max_speed_mps, 3),
        "iterations": res.iterations,
    }


def _certified(n: int, knots: F64, iters: int) -> dict[str, object]:
    """The reference's plan, certified as ours is (continuous-time separation, speed, acceleration)."""
    sc = antipodal_swap(n)
    t = np.linspace(0, sc.duration_s, knots.shape[1])
    cert = certify(Trajectory.from_positions(t, knots))
    ok = cert.min_separation_m >= 1.0 - 1e-3 and cert.max_speed_mps <= 0.8 + 1e-3
    return {
        "reference_verified": ok,
        "reference_min_sep_m": round(cert.min_separation_m, 3),
        "reference_max_speed_mps": round(cert.max_speed_mps, 3),
        "reference_iterations": iters,
    }


def _ours_swap(n: int) -> Callable[[], object]:
    sc = antipodal_swap(n)
    return lambda: plan_transition(sc.start_m, sc.end_m, sc.duration_s, ScpConfig())


def _reference_swap(n: int, keep: list[tuple[F64, int]]) -> Callable[[], object]:
    from bench.planner_reference import reference_scp

    sc = antipodal_swap(n)
    return lambda: keep.append(reference_scp(sc.start_m, sc.end_m, sc.duration_s))


def bench_swaps(reference_sizes: tuple[int, ...]) -> list[dict[str, object]]:
    """Ours at N = 24, 50, 100, 500; against the cvxpy reference (interleaved, five rounds) where asked."""
    rows = []
    for n in (24, 50, 100, 500):
        _, info = _swap(n)
        if n not in reference_sizes:
            t = interleaved({"ours": _ours_swap(n)})["ours"]
            rows.append(report(f"scp_swap_{n}", t.median_s, None, spread=t.text(), **info, command=COMMAND))
            continue
        # No warm-up on either side: one reference solve takes minutes here. The plan it returned last is
        # the one certified.
        kept: list[tuple[F64, int]] = []
        both = interleaved({"ours": _ours_swap(n), "reference": _reference_swap(n, kept)}, warmup=0)
        check = _certified(n, *kept[-1])
        rows.append(report_pair(f"scp_swap_{n}", both["ours"], both["reference"], COMMAND, **info, **check))
    return rows


def _lsap_case(n: int) -> tuple[F64, F64]:
    grid = sample_formation(MotionParams(shape=GridShape(rows=25, cols=40), scale_m=160.0), n, [0.0]).pos_m[
        :, 0
    ]
    circle = sample_formation(MotionParams(shape=CircleShape(), scale_m=360.0, x_m=20.0), n, [0.0]).pos_m[
        :, 0
    ]
    return grid, circle


def _ours_lsap_validate(start: F64, end: F64, ids: list[str]) -> object:
    a = assign(start, end, required_m=LIM.separation_m)
    t = np.linspace(0.0, 300.0, 301)
    traj = Trajectory.from_positions(t, LineTransition(start, end[a.target], 300.0).sample(t))
    return validate(traj, LIM, ids, [ClipSpan(0, 300, "tr-1")])


def _reference_lsap_validate(start: F64, end: F64) -> int:
    """The same LSAP (scipy's, on squared distances), then the sample-wise numpy validator."""
    from scipy.optimize import linear_sum_assignment

    cost = ((start[:, None, :] - end[None, :, :]) ** 2).sum(-1)
    _, cols = linear_sum_assignment(cost)
    t = np.linspace(0.0, 300.0, 301)
    traj = Trajectory.from_positions(t, LineTransition(start, end[cols], 300.0).sample(t))
    return _reference_validate(traj)


def bench_lsap() -> dict[str, object]:
    n = 1000
    start, end = _lsap_case(n)
    ids = vessel_ids(n)
    t = interleaved(
        {
            "ours": lambda: _ours_lsap_validate(start, end, ids),
            "reference": lambda: _reference_lsap_validate(start, end),
        }
    )
    return report_pair("lsap_plus_validation_1000", t["ours"], t["reference"], COMMAND, goal="ours <= 1.0 s")


def _show_24() -> Trajectory:
    t = np.linspace(0.0, 300.0, 3001)
    params = MotionParams(shape=CircleShape(), scale_m=30.0)
    f = sample_formation(params.model_copy(update={"phase": 0.0}), 24, [0.0])
    spin = 0.02 * t
    rot = np.stack([np.cos(spin), -np.sin(spin), np.sin(spin), np.cos(spin)], -1).reshape(-1, 2, 2)
    pos = np.einsum("kij,nj->nki", rot, f.pos_m[:, 0])
    return Trajectory.from_positions(t, pos)


def _reference_validate(traj: Trajectory) -> int:
    return reference_validate(traj.pos_m, traj.heading_rad, traj.dt_s, LIM)


def bench_validate() -> dict[str, object]:
    traj = _show_24()
    ids = vessel_ids(24)
    spans = [ClipSpan(0, 300, "m-1")]
    t = interleaved(
        {"ours": lambda: validate(traj, LIM, ids, spans), "reference": lambda: _reference_validate(traj)}
    )
    checked = validate(traj, LIM, ids, spans)
    return report_pair(
        "validate_24v_5min",
        t["ours"],
        t["reference"],
        COMMAND,
        goal="ours <= 0.100 s",
        ours_ok=checked.ok,
        reference_breaches=_reference_validate(traj),
    )


def bench_reference_once(n: int) -> dict[str, object]:
    """When five rounds of the reference do not fit (minutes each): one timed reference run, certified,
    beside ours' five rounds, and no ratio (a ratio needs five rounds of both)."""
    from bench.planner_reference import reference_scp

    sc = antipodal_swap(n)
    t0 = time.perf_counter()
    knots, iters = reference_scp(sc.start_m, sc.end_m, sc.duration_s)
    once = time.perf_counter() - t0
    ours = interleaved({"ours": _ours_swap(n)})["ours"]
    return report(
        f"scp_swap_{n}_reference_once",
        ours.median_s,
        None,
        ours_spread=ours.text(),
        reference_one_run_s=round(once, 1),
        **_certified(n, knots, iters),
        command=COMMAND + " (WOW_BENCH_REFERENCE_ONCE=24)",
    )


def run() -> list[dict[str, object]]:
    once = os.environ.get("WOW_BENCH_REFERENCE_ONCE")
    if once:
        return [bench_reference_once(int(once))]
    sizes = tuple(int(x) for x in os.environ.get("WOW_BENCH_REFERENCE_SIZES", "24,50").split(",") if x)
    return [*bench_swaps(sizes), bench_lsap(), bench_validate()]


if __name__ == "__main__":
    run() if len(sys.argv) == 1 else None
