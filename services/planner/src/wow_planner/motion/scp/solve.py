"""The SCP driver: seed, then iterate linearise → solve → certify until the plan is safe and settled."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline

from wow_planner.motion.assignment import min_pair_distance
from wow_planner.motion.certificate import Certificate, certify, interval_pairs, segment_closest
from wow_planner.motion.profiles import progress
from wow_planner.motion.scp.config import ScpConfig
from wow_planner.motion.scp.qp import FleetQp
from wow_planner.motion.scp.seed import keep_right
from wow_planner.motion.trajectory import Trajectory

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
SPEED_MARGIN = 0.97
ACCEL_MARGIN = 0.85
SEPARATION_MARGIN = 0.01
"""The QP keeps a little below the limits, because the smooth spline through the knots overshoots slightly."""


class ScpError(ValueError):
    """The transition is infeasible as posed (formations too tight, or too little time)."""


@dataclass(frozen=True)
class ScpResult:
    trajectory: Trajectory
    """Dense, smooth trajectory (cubic spline through the knots) at the output rate."""
    knots: Trajectory
    """The optimised knots themselves."""
    certificate: Certificate
    iterations: int
    verified: bool
    """The certificate meets separation, speed and acceleration limits."""
    elapsed_s: float


@dataclass(frozen=True)
class _Slots:
    normal: F64
    rhs: F64
    active: npt.NDArray[np.bool_]


def plan_transition(
    start_m: F64,
    end_m: F64,
    duration_s: float,
    cfg: ScpConfig,
    *,
    start_vel_mps: F64 | None = None,
    end_vel_mps: F64 | None = None,
    out_rate_hz: float = 10.0,
    clock: Callable[[], float] = time.perf_counter,
) -> ScpResult:
    """Collision-free, dynamically feasible trajectories from start_m[i] to end_m[i] in duration_s."""
    t0 = clock()
    n = len(start_m)
    v0 = np.zeros_like(start_m) if start_vel_mps is None else start_vel_mps
    v1 = np.zeros_like(end_m) if end_vel_mps is None else end_vel_mps
    _check_posed(start_m, end_m, duration_s, cfg)
    k = cfg.steps
    t = np.linspace(0.0, duration_s, k + 1)
    dt = float(t[1] - t[0])
    # The seed keeps below the QP's own (inscribed-octagon) limits, so every vessel's first QP is feasible.
    prev = keep_right(
        start_m,
        end_m,
        t,
        progress(t / duration_s, "min-jerk", 1.0),
        cfg.r_safe_m * 1.05,
        cfg.detour_rounds,
        cfg.v_max_mps * SPEED_MARGIN,
        cfg.a_max_mps2 * ACCEL_MARGIN,
    )
    fixed = _fixed_knots(start_m, end_m, v0, v1, dt)
    prev[:, [0, 1, k - 1, k]] = fixed
    tight = ScpConfig(
        **{
            **cfg.__dict__,
            "v_max_mps": cfg.v_max_mps * SPEED_MARGIN,
            "a_max_mps2": cfg.a_max_mps2 * ACCEL_MARGIN,
        }
    )
    qp = FleetQp(n, tight, dt)
    iterations = 0
    effort = _effort(prev, dt)
    v_knot, a_knot = tight.v_max_mps, tight.a_max_mps2
    for iterations in range(1, cfg.max_iter + 1):  # noqa: B007 - the count is reported after the loop
        nxt = _iterate(qp, prev, fixed, t, cfg)
        moved = float(np.max(np.abs(nxt - prev)))
        new_effort = _effort(nxt, dt)
        settled = moved < cfg.tol_m or (effort - new_effort) <= cfg.rel_tol * effort
        prev, effort = nxt, new_effort
        if not settled:
            continue
        cert = _certify(t, prev, v0, v1, cfg)
        if cert.satisfies(cfg.r_safe_m, cfg.v_max_mps, cfg.a_max_mps2):
            break
        # The smooth spline through the knots overshoots the knots' own speed and acceleration a little;
        # tighten the knots' limits by the overshoot seen and go on.
        v_knot *= min(1.0, 0.98 * cfg.v_max_mps / max(cert.max_speed_mps, 1e-9))
        a_knot *= min(1.0, 0.98 * cfg.a_max_mps2 / max(cert.max_accel_mps2, 1e-9))
        qp.set_dynamic_limits(v_knot, a_knot)
    cert = _certify(t, prev, v0, v1, cfg)
    ok = cert.satisfies(cfg.r_safe_m, cfg.v_max_mps, cfg.a_max_mps2)
    dense = _dense(t, prev, v0, v1, out_rate_hz)
    return ScpResult(dense, Trajectory.from_positions(t, prev), cert, iterations, ok, clock() - t0)


def _check_posed(start: F64, end: F64, duration_s: float, cfg: ScpConfig) -> None:
    for name, pts in (("start", start), ("end", end)):
        gap = min_pair_distance(pts)
        if gap < cfg.r_safe_m:
            raise ScpError(f"{name} formation has two vessels {gap:.3f} m apart (< {cfg.r_safe_m} m)")
    dist = float(np.max(np.hypot(*(end - start).T))) if len(start) else 0.0
    # The seed's minimum-jerk line peaks at 1.875·d/T in speed and 5.77·d/T² in acceleration, and keeps
    # below the QP's inscribed limits (about 0.83 of v_max and 0.72 of a_max).
    by_speed = 1.875 * dist / (0.83 * cfg.v_max_mps)
    by_accel = math.sqrt(5.78 * dist / (0.72 * cfg.a_max_mps2))
    need = max(by_speed, by_accel)
    if duration_s < need:
        raise ScpError(_too_short(dist, duration_s, need, by_speed >= by_accel, cfg))
    if cfg.steps < 4:
        raise ScpError("SCP needs at least 4 steps")


def _too_short(dist: float, duration_s: float, need: float, speed_binds: bool, cfg: ScpConfig) -> str:
    """Which limit binds, and what the hull alone would allow (a trapezoid at the full limits)."""
    v, a = cfg.v_max_mps, cfg.a_max_mps2
    floor = dist / v + v / a if dist >= v * v / a else 2 * math.sqrt(dist / a)
    binds = f"the speed limit {v:.3g} m/s" if speed_binds else f"the acceleration limit {a:.3g} m/s²"
    return (
        f"moving {dist:.3g} m needs at least {need:.3g} s for this planner ({binds} binds: its smooth seed "
        f"peaks at 1.875× the mean speed and keeps inside 0.83 of the limits); the hull alone could do it "
        f"in {floor:.3g} s with no smoothing; got {duration_s:.3g} s"
    )


def _fixed_knots(start: F64, end: F64, v0: F64, v1: F64, dt: float) -> F64:
    """Knots 0, 1, K−1, K pin the boundary positions and velocities."""
    return np.stack([start, start + v0 * dt, end - v1 * dt, end], axis=1)


def _iterate(qp: FleetQp, prev: F64, fixed: F64, t: F64, cfg: ScpConfig) -> F64:
    k = cfg.steps
    rho = cfg.trust_m
    lower, upper = prev - rho, prev + rho
    lower[:, [0, 1, k - 1, k]] = upper[:, [0, 1, k - 1, k]] = fixed
    qp.set_positions(lower, upper)
    slots = _slots(prev, t, cfg)
    qp.set_slots(slots.normal, slots.rhs, slots.active)
    # A vessel whose QP fails keeps its previous knots (FleetQp does that); the certificate has the last word.
    pos, _slack, _status = qp.solve(prev)
    # ADMM meets equalities only to its tolerance; the boundary knots must be exact, so project them.
    pos[:, [0, 1, k - 1, k]] = fixed
    return pos


def _slots(prev: F64, t: F64, cfg: ScpConfig) -> _Slots:
    """Linearise every near pair per interval into two half-planes, one per vessel, nearest first.

    A pair's demand is R (plus a small margin for solver tolerance) on the straight chord, plus the bow of the
    smooth path away from the chord where the previous iterate already affords it: a feasible iterate then
    stays feasible, so every QP improves on the last instead of trading effort for slack.
    """
    n, k = prev.shape[0], cfg.steps
    bow = _bow(prev, float(t[1] - t[0]))
    reach = cfg.r_safe_m * 1.1 + 2 * float(bow.max(initial=0.0)) + 2 * math.sqrt(2) * cfg.trust_m
    i, j, kk, dist = interval_pairs(Trajectory.from_positions(t, prev), reach)
    base = cfg.r_safe_m * (1.0 + SEPARATION_MARGIN)
    want = base + bow[i] + bow[j]
    need = np.where(dist >= base, np.minimum(want, dist), want)
    normal_ij = _normals(prev, i.astype(np.int64), j.astype(np.int64), kk.astype(np.int64))
    vessel = np.concatenate([i, j])
    other = np.concatenate([j, i])
    interval = np.concatenate([kk, kk])
    normal = np.concatenate([normal_ij, -normal_ij])
    need2 = np.concatenate([need, need])
    order = np.lexsort((np.concatenate([dist, dist]), interval, vessel))
    vessel, other, interval, normal, need2 = (a[order] for a in (vessel, other, interval, normal, need2))
    group = vessel * k + interval
    first = np.r_[0, np.flatnonzero(np.diff(group)) + 1] if len(group) else np.empty(0, dtype=np.int64)
    rank = np.arange(len(group)) - np.repeat(first, np.diff(np.r_[first, len(group)]))
    keep = rank < cfg.slots
    out_n = np.zeros((n, k, cfg.slots, 2))
    out_r = np.zeros((n, k, cfg.slots, 2))
    active = np.zeros((n, k, cfg.slots), dtype=bool)
    v, o, iv, nm, rk, nd = (a[keep] for a in (vessel, other, interval, normal, rank, need2))
    for end in (0, 1):
        mid = (prev[v, iv + end] + prev[o, iv + end]) / 2
        out_r[v, iv, rk, end] = np.einsum("pc,pc->p", nm, mid) + nd / 2
    out_n[v, iv, rk] = nm
    active[v, iv, rk] = True
    return _Slots(out_n, out_r, active)


def _normals(prev: F64, i: I64, j: I64, k: I64) -> F64:
    """Unit normal from j to i at the pair's closest approach on the interval's chord."""
    d0 = prev[i, k] - prev[j, k]
    d1 = prev[i, k + 1] - prev[j, k + 1]
    _, u = segment_closest(d0, d1)
    d = d0 + u[:, None] * (d1 - d0)
    norm = np.hypot(d[:, 0], d[:, 1])
    degenerate = norm < 1e-9
    if degenerate.any():
        # Coincident vessels: separate across their relative motion (keep right), else by index.
        e = (d1 - d0)[degenerate]
        fallback = np.stack([e[:, 1], -e[:, 0]], -1)
        small = np.hypot(fallback[:, 0], fallback[:, 1]) < 1e-12
        fallback[small] = np.array([1.0, 0.0])
        d[degenerate] = fallback
        norm = np.hypot(d[:, 0], d[:, 1])
    return d / norm[:, None]


def _effort(pos: F64, dt: float) -> float:
    """Control effort Σ‖a‖²·dt over all vessels [m²/s³]."""
    acc = np.diff(pos, n=2, axis=1) / dt**2
    return float(np.sum(acc * acc) * dt)


def _bow(pos: F64, dt: float) -> F64:
    acc = np.diff(pos, n=2, axis=1) / dt**2
    return np.asarray(np.max(np.hypot(acc[..., 0], acc[..., 1]), axis=1) * dt**2 / 8.0, dtype=np.float64)


def _spline(t: F64, knots: F64, v0: F64, v1: F64) -> CubicSpline:
    return CubicSpline(t, knots, axis=1, bc_type=((1, v0), (1, v1)))


def _dense(t: F64, knots: F64, v0: F64, v1: F64, rate_hz: float) -> Trajectory:
    """The smooth trajectory through the knots, clamped to the boundary velocities."""
    n_out = math.ceil(t[-1] * rate_hz - 1e-9) + 1  # at least rate_hz: the spacing never exceeds 1/rate
    td = np.linspace(0.0, t[-1], n_out)
    return Trajectory.from_positions(td, _spline(t, knots, v0, v1)(td))


CERT_BOW_M = 0.002
"""Resolution of the certificate: samples are close enough that a path bows at most this far off a chord."""


def _certify(t: F64, knots: F64, v0: F64, v1: F64, cfg: ScpConfig) -> Certificate:
    """Certify the spline itself. Its acceleration is linear between knots, so the exact maximum of |a| is at
    a knot; that bounds how far the path strays from the chord between certificate samples, which can then be
    as sparse as that bound allows."""
    spline = _spline(t, knots, v0, v1)
    acc = spline(t, 2)
    a_bound = np.max(np.hypot(acc[..., 0], acc[..., 1]), axis=1)
    a_top = max(float(a_bound.max(initial=0.0)), 1e-6)
    dt_cert = min(float(t[1] - t[0]) / 4, math.sqrt(8 * CERT_BOW_M / a_top), 1.0)
    tc = np.linspace(0.0, t[-1], math.ceil(t[-1] / dt_cert) + 1)
    vel = spline(tc, 1)
    # Between certificate samples the speed can rise by at most |a|·dt/2 above the larger endpoint.
    speed = float(np.max(np.hypot(vel[..., 0], vel[..., 1]))) + a_top * dt_cert / 2
    traj = Trajectory.from_positions(tc, spline(tc))
    return certify(traj, near_m=cfg.r_safe_m * 4, accel_bound_mps2=a_bound, speed_bound_mps=speed)
