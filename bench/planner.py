"""Motion-engine benchmarks: the antipodal swap, LSAP + validation at 1000 vessels, whole-show validation.

Each figure runs the straightforward reference and ours in the same run and prints the ratio.
Goals: swap N=24 ≤ 0.5 s, N=100 ≤ 3 s, N=500 ≤ 60 s (verified); LSAP + validation of 1000 vessels ≤ 1 s;
validation of a 24-vessel, 5-minute show ≤ 100 ms.
"""

from __future__ import annotations

import os
import sys
import time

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

from bench.common import report, timeit

F64 = npt.NDArray[np.float64]
AREA = np.array([[-500.0, -500.0], [500.0, -500.0], [500.0, 500.0], [-500.0, 500.0]])
LIM = Limits(0.8, 1.0, 1.0, 0.75, AREA, 1.0)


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


def _reference_swap(n: int) -> tuple[float, dict[str, object]]:
    from bench.planner_reference import reference_scp

    sc = antipodal_swap(n)
    t0 = time.perf_counter()
    knots, iters = reference_scp(sc.start_m, sc.end_m, sc.duration_s)
    elapsed = time.perf_counter() - t0
    t = np.linspace(0, sc.duration_s, knots.shape[1])
    cert = certify(Trajectory.from_positions(t, knots))
    return elapsed, {"reference_min_sep_m": round(cert.min_separation_m, 3), "reference_iterations": iters}


def bench_swaps(reference_sizes: tuple[int, ...]) -> list[dict[str, object]]:
    rows = []
    anchors = {24: 7.0, 50: 20.6, 100: 77.0}
    for n in (24, 50, 100, 500):
        ours, info = _swap(n)
        if n in reference_sizes:
            ref, rinfo = _reference_swap(n)
            rows.append(report(f"scp_swap_{n}", ours, ref, **info, **rinfo))
        else:
            extra = {"anchor_s_from_issue": anchors[n]} if n in anchors else {}
            rows.append(report(f"scp_swap_{n}", ours, None, **info, **extra))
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


def _reference_lsap_validate(start: F64, end: F64) -> float:
    """Same LSAP, then validation the straightforward way: every pair at every sample."""
    from scipy.optimize import linear_sum_assignment

    cost = ((start[:, None, :] - end[None, :, :]) ** 2).sum(-1)
    _, cols = linear_sum_assignment(cost)
    t = np.linspace(0.0, 300.0, 301)
    pos = LineTransition(start, end[cols], 300.0).sample(t)
    worst = np.inf
    for k in range(len(t)):
        d = pos[:, None, k] - pos[None, :, k]
        dist = np.hypot(d[..., 0], d[..., 1])
        np.fill_diagonal(dist, np.inf)
        worst = min(worst, float(dist.min()))
    return worst


def bench_lsap() -> dict[str, object]:
    n = 1000
    start, end = _lsap_case(n)
    ids = vessel_ids(n)
    ours = timeit(lambda: _ours_lsap_validate(start, end, ids), repeat=3)
    ref = timeit(lambda: _reference_lsap_validate(start, end), repeat=1, warmup=0)
    return report("lsap_plus_validation_1000", ours["median_s"], ref["median_s"], goal="<= 1.0 s")


def _show_24() -> Trajectory:
    t = np.linspace(0.0, 300.0, 3001)
    params = MotionParams(shape=CircleShape(), scale_m=30.0)
    f = sample_formation(params.model_copy(update={"phase": 0.0}), 24, [0.0])
    spin = 0.02 * t
    rot = np.stack([np.cos(spin), -np.sin(spin), np.sin(spin), np.cos(spin)], -1).reshape(-1, 2, 2)
    pos = np.einsum("kij,nj->nki", rot, f.pos_m[:, 0])
    return Trajectory.from_positions(t, pos)


def _reference_validate(traj: Trajectory) -> int:
    """The straightforward vectorised validator a competent numpy user writes: per step, chord speed,
    second-difference acceleration and yaw rate against the limits, the show area as the square's bounds
    less the margin, and every pair's distance at every sample (broadcast in blocks of 200 samples).
    Leaves out what ours adds: the curve between samples (exact speed and acceleration of the flown
    Hermite, the chords' closest approach and the curve's bow), thrust by body direction with drag, and
    naming spans and clips. Returns the number of breaches."""
    pos, dt = traj.pos_m, traj.dt_s
    step = np.diff(pos, axis=1) / dt
    speed = np.hypot(step[..., 0], step[..., 1])
    acc = np.diff(step, axis=1) / dt
    yaw = np.abs(np.diff(traj.heading_rad, axis=1)) / dt
    bad = int(
        (speed > LIM.max_speed_mps).sum() + (np.hypot(acc[..., 0], acc[..., 1]) > LIM.max_accel_mps2).sum()
    )
    bad += int((yaw > LIM.max_yaw_rate_radps).sum())
    inner = np.abs(AREA).max() - LIM.area_margin_m
    bad += int((np.abs(pos) > inner).any(axis=-1).sum())
    n = pos.shape[0]
    upper = np.triu(np.ones((n, n), dtype=bool), 1)
    for k in range(0, pos.shape[1], 200):
        blk = pos[:, k : k + 200]
        d = blk[:, None] - blk[None, :]
        close = np.hypot(d[..., 0], d[..., 1]) < LIM.separation_m
        bad += int((close & upper[..., None]).sum())
    return bad


def bench_validate() -> dict[str, object]:
    traj = _show_24()
    ids = vessel_ids(24)
    spans = [ClipSpan(0, 300, "m-1")]
    ours = timeit(lambda: validate(traj, LIM, ids, spans), repeat=7)
    ref = timeit(lambda: _reference_validate(traj), repeat=7)
    checked = validate(traj, LIM, ids, spans)
    return report(
        "validate_24v_5min",
        ours["median_s"],
        ref["median_s"],
        goal="<= 0.100 s",
        ours_ok=checked.ok,
        reference_breaches=_reference_validate(traj),
    )


def run() -> list[dict[str, object]]:
    sizes = tuple(int(x) for x in os.environ.get("WOW_BENCH_REFERENCE_SIZES", "24,50").split(",") if x)
    return [*bench_swaps(sizes), bench_lsap(), bench_validate()]


if __name__ == "__main__":
    run() if len(sys.argv) == 1 else None
