"""Feasibility validation of a whole show, per vessel and instant.

Each violation names the vessel(s), the time span, the worst magnitude and the clip that produced the motion,
so the Studio can highlight it. Pairwise separation uses the spatial hash, never all pairs of a big fleet.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from wow_proto.flight import NEAR_M, Measured, measure, summarize
from wow_proto.rest import ValidationReport, Violation, ViolationType

from wow_planner.motion.area import area_field
from wow_planner.motion.limits import Limits
from wow_planner.motion.trajectory import Trajectory

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
MAX_VIOLATIONS = 500
"""Beyond this the report is truncated: the first few hundred are what an artist can act on."""


@dataclass(frozen=True)
class ClipSpan:
    t_start_s: float
    """[s; show time]"""
    t_end_s: float
    """[s; show time]"""
    clip_id: str


class ClipIndex:
    """Which clip produced the motion at a show time."""

    def __init__(self, spans: Sequence[ClipSpan]) -> None:
        self.spans = sorted(spans, key=lambda s: s.t_start_s)
        self._starts = np.array([s.t_start_s for s in self.spans])

    def at(self, t_s: float) -> str | None:
        i = int(np.searchsorted(self._starts, t_s + 1e-9, side="right")) - 1
        if i < 0:
            return None
        span = self.spans[i]
        return span.clip_id if t_s <= span.t_end_s + 1e-9 else None

    def blame(self, t0_s: float, t1_s: float) -> str | None:
        """The clip at the start of a span, else the first clip inside it: a formation held before its clip
        starts (or after it ends) is still that clip's motion, so the Studio can point at it."""
        at = self.at(t0_s)
        if at is not None:
            return at
        for span in self.spans:
            if span.t_start_s < t1_s + 1e-9 and t0_s < span.t_end_s + 1e-9:
                return span.clip_id
        return None


def runs(mask: npt.NDArray[np.bool_]) -> tuple[I64, I64, I64]:
    """Contiguous True runs per row of a 2-D mask: (row, first column, last column) each."""
    padded = np.zeros((mask.shape[0], mask.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = mask
    edges = np.diff(padded, axis=1)
    rows_s, starts = np.nonzero(edges == 1)
    _, ends = np.nonzero(edges == -1)
    return rows_s.astype(np.int64), starts.astype(np.int64), (ends - 1).astype(np.int64)


@dataclass
class _Collector:
    traj: Trajectory
    ids: Sequence[str]
    clips: ClipIndex
    out: list[Violation]

    def add_runs(
        self,
        kind: ViolationType,
        mask: npt.NDArray[np.bool_],
        values: F64,
        limit: float,
        unit: str,
        worst: str,
    ) -> None:
        rows, first, last = runs(mask)
        for r, a, b in zip(rows, first, last, strict=True):
            seg = values[r, a : b + 1]
            mag = float(seg.max() if worst == "max" else seg.min())
            self.add(kind, [self.ids[r]], a, b, mag, limit, unit)

    def add(
        self, kind: ViolationType, vessels: list[str], a: int, b: int, mag: float, limit: float, unit: str
    ) -> None:
        if len(self.out) >= MAX_VIOLATIONS:
            return
        t = self.traj.t_s
        t0, t1 = float(t[min(a, len(t) - 1)]), float(t[min(b + 1, len(t) - 1)])
        clip = self.clips.blame(t0, t1)
        who = " and ".join(vessels)
        self.out.append(
            Violation(
                kind=kind,
                vessel_ids=vessels,
                t_start_s=t0,
                t_end_s=t1,
                magnitude=mag,
                limit=limit,
                unit=unit,
                clip_id=clip,
                message=f"{kind}: {who} reach {mag:.3f} {unit} (limit {limit:.3f}) at {t0:.1f} s",
            )
        )


def _norm(v: F64) -> F64:
    return np.asarray(np.hypot(v[..., 0], v[..., 1]), dtype=np.float64)


def _motion_checks(c: _Collector, m: Measured, lim: Limits, jump: npt.NDArray[np.bool_]) -> None:
    """Speed, acceleration (as thrust when the hull is known) and yaw rate, per interval of the curve."""
    speed = m.speed_mps
    c.add_runs("continuity", jump, speed, lim.max_speed_mps, "m/s", "max")
    c.add_runs(
        "speed", (speed > lim.max_speed_mps * (1 + 1e-6)) & ~jump, speed, lim.max_speed_mps, "m/s", "max"
    )
    near_jump = _widen(jump)
    if m.thrust_ratio is not None:
        ratio = m.thrust_ratio
        c.add_runs("accel", (ratio > 1 + 1e-6) & ~near_jump, ratio, 1.0, "× thrust", "max")
    else:
        accel = m.accel_mps2
        over = (accel > lim.max_accel_mps2 * (1 + 1e-6)) & ~near_jump
        c.add_runs("accel", over, accel, lim.max_accel_mps2, "m/s²", "max")
    yaw = m.yaw_rate_radps
    c.add_runs(
        "yaw_rate", yaw > lim.max_yaw_rate_radps * (1 + 1e-6), yaw, lim.max_yaw_rate_radps, "rad/s", "max"
    )


def _widen(mask: npt.NDArray[np.bool_], by: int = 1) -> npt.NDArray[np.bool_]:
    """A mask and `by` neighbours each side along axis 1: the intervals around a jump bend with it."""
    out = mask.copy()
    for s in range(1, min(by, mask.shape[1]) + 1):
        out[:, s:] |= mask[:, :-s]
        out[:, :-s] |= mask[:, s:]
    return out


def _boundary_check(c: _Collector, m: Measured, lim: Limits, jump: npt.NDArray[np.bool_]) -> None:
    depth = area_field(lim.area_m).depth_below(c.traj.pos_m, lim.area_margin_m)
    # A jump is its own violation; the spline rings around it (×0.27 per sample), so leave 8 out.
    bow = np.where(_widen(jump, 8), 0.0, m.accel_mps2 * m.dt_s**2 / 8.0)
    if bow.size:  # the curve between two samples may bow out by this much [m]
        depth = depth - np.maximum(np.pad(bow, ((0, 0), (0, 1))), np.pad(bow, ((0, 0), (1, 0))))
    outside = depth < lim.area_margin_m - 1e-9
    c.add_runs("boundary", outside, lim.area_margin_m - depth, lim.area_margin_m, "m", "max")


def _separation_check(c: _Collector, m: Measured, lim: Limits) -> None:
    i, j, k, dist = m.pairs
    bad = dist < lim.separation_m - 1e-9
    if not bad.any():
        return
    bi, bj, bk, bd = i[bad], j[bad], k[bad], dist[bad]
    order = np.lexsort((bk, bj, bi))
    bi, bj, bk, bd = bi[order], bj[order], bk[order], bd[order]
    new = np.r_[True, (np.diff(bi) != 0) | (np.diff(bj) != 0) | (np.diff(bk) > 1)]
    starts = np.flatnonzero(new)
    ends = np.r_[starts[1:], len(bi)]
    for s, e in zip(starts, ends, strict=True):
        c.add(
            "separation",
            [c.ids[bi[s]], c.ids[bj[s]]],
            int(bk[s]),
            int(bk[e - 1]),
            float(bd[s:e].min()),
            lim.separation_m,
            "m",
        )


def validate(
    traj: Trajectory,
    lim: Limits,
    vessel_ids: Sequence[str],
    spans: Sequence[ClipSpan] = (),
    *,
    clock: Callable[[], float] = time.perf_counter,
) -> ValidationReport:
    """Check the curve the vessels fly through the trajectory's samples and tangents (wow_proto.flight):
    the report's figures are wow_proto.flight's, the same every other tool prints."""
    t0 = clock()
    collector = _Collector(traj, vessel_ids, ClipIndex(spans), [])
    curves = traj.curves()
    measured = measure(curves, lim.vessel, near_m=max(NEAR_M, 2 * lim.separation_m))
    jump = curves.jumps(lim.max_speed_mps)
    _motion_checks(collector, measured, lim, jump)
    _boundary_check(collector, measured, lim, jump)
    _separation_check(collector, measured, lim)
    figs = summarize(measured, list(vessel_ids))
    return ValidationReport(
        ok=not collector.out,
        violations=collector.out,
        min_separation_m=figs.min_separation_m,
        max_speed_mps=figs.max_speed_mps,
        max_accel_mps2=figs.max_accel_mps2,
        figures=figs,
        speed_every_heading_mps=None if lim.vessel is None else lim.vessel.speed_every_heading_mps(),
        elapsed_s=clock() - t0,
    )
