"""The curve a vessel flies, and the figures of a show measured on it: one function for every tool.

Between two motion samples a vessel follows the cubic Hermite through the stored positions and velocities
(``Show.motion_at``, the vessel agent's reference). On each interval that curve is a cubic in the interval
fraction f ∈ [0, 1], so its velocity is quadratic and its acceleration linear in f. That makes the figures
exact or provably bounded, never sampled:
- acceleration: linear on an interval, so its largest norm is at one of the interval's ends;
- speed and yaw rate: the largest value of a quadratic, at an end or where its derivative vanishes;
- thrust: m·a plus drag against what the X-drive gives in that body direction, at sub-samples, with the
  demand raised and the capacity lowered by what can change between them (so a pass is a pass);
- separation: the chords' exact closest approach less how far each curve bows off its chord (dt²/8 · |a|).

The compiler's validation, ``wow show inspect``, the SITL gate and ``wow sim`` all call ``figures`` (or the
interval arrays under it), so they agree on a show's max speed, acceleration and closest approach.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from pydantic import Field

from wow_proto.base import WowModel
from wow_proto.ids import VesselId
from wow_proto.show import ShowLimits
from wow_proto.show_sampler import Show
from wow_proto.spatial import chord_pairs
from wow_proto.vessel import VesselConstants

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
THRUST_SUBSTEPS = 16
"""Sub-samples per interval for the thrust check; the padding makes the verdict independent of it [1]."""
FINE_SUBSTEPS = 128
"""Sub-samples for the intervals that set the maximum or sit near the limit [1]."""
TELEPORT_FACTOR = 3.0
"""A chord faster than this many times the speed limit is a jump (a discontinuity), not speeding [1]."""
SPEED_TOL_MPS = 1e-5
"""Largest amount a reported interval speed may exceed the exact maximum (it never falls below) [m/s]."""
TILE = 20_000
"""Vessel-intervals per tile of the thrust check: its sub-sampled arrays stay a few MB [1]."""
NEAR_M = 5.0
"""Pairs farther apart than this never set the closest approach when a nearer pair exists [m]."""


class VesselFigures(WowModel):
    vessel_id: VesselId
    max_speed_mps: float = Field(ge=0, description="Largest speed on the flown curve [m/s]")
    max_accel_mps2: float = Field(ge=0, description="Largest acceleration on the flown curve [m/s²]")
    min_separation_m: float | None = Field(
        default=None,
        description="Closest approach to any other vessel, a lower bound over continuous time [m]",
    )


class FlightFigures(WowModel):
    """A show's figures on the curve the boats fly (see wow_proto.flight)."""

    max_speed_mps: float = Field(ge=0, description="Largest speed on the flown curve, jumps included [m/s]")
    max_accel_mps2: float = Field(ge=0, description="Largest acceleration on the flown curve [m/s²]")
    max_yaw_rate_radps: float = Field(ge=0, description="Largest yaw rate on the flown curve [rad/s]")
    max_thrust_ratio: float | None = Field(
        default=None, ge=0, description="Largest thrust needed over thrust available (1 = at the limit) [1]"
    )
    min_separation_m: float | None = Field(
        default=None,
        description="Closest approach of any two vessels, a lower bound over continuous time [m]",
    )
    closest_vessels: list[VesselId] = Field(default_factory=list, max_length=2)
    closest_time_s: float | None = Field(
        default=None, description="When the closest approach is [s; show time]"
    )
    per_vessel: list[VesselFigures] = Field(default_factory=list, max_length=5000)


@dataclass(frozen=True)
class Curves:
    """The fleet's flown curves: knots every dt_s, with positions, velocities, headings and yaw rates."""

    dt_s: float
    pos_m: F64
    """[m; local ENU], shape (N, K, 2)"""
    vel_mps: F64
    """Tangents at the knots [m/s; local ENU], shape (N, K, 2)"""
    heading_rad: F64
    """[rad; ENU, unwrapped], shape (N, K)"""
    yaw_rate_radps: F64
    """[rad/s], shape (N, K)"""

    @classmethod
    def of(cls, show: Show) -> Curves:
        """The flown curves of a decoded show."""
        x, vx, y, vy, psi, r = show.stacked_motion()
        pos, vel = np.stack([x, y], axis=-1), np.stack([vx, vy], axis=-1)
        return cls(1.0 / show.header.motion_rate_hz, pos, vel, psi, r)

    @property
    def n_vessels(self) -> int:
        return int(self.pos_m.shape[0])

    @property
    def n_intervals(self) -> int:
        return max(int(self.pos_m.shape[1]) - 1, 0)

    # ---- the cubic on each interval: p(f) = p0 + m0·f + c·f² + d·f³, m = v·dt ----------------------
    def _cd(self) -> tuple[F64, F64, F64]:
        return self._coefficients

    @functools.cached_property
    def _coefficients(self) -> tuple[F64, F64, F64]:
        """(m0, c, d) per interval, computed once: every figure reads them."""
        p, m = self.pos_m, self.vel_mps * self.dt_s
        delta = p[:, 1:] - p[:, :-1]
        m0, m1 = m[:, :-1], m[:, 1:]
        return m0, 3 * delta - 2 * m0 - m1, m0 + m1 - 2 * delta

    def accel_ends_mps2(self) -> tuple[F64, F64]:
        """Acceleration at the start and end of each interval [m/s²; local ENU], each (N, K−1, 2)."""
        _, c, d = self._cd()
        dt2 = self.dt_s * self.dt_s
        return 2 * c / dt2, (2 * c + 6 * d) / dt2

    def accel_max_mps2(self) -> F64:
        """Largest acceleration norm per interval (exact: it is linear in time), shape (N, K−1)."""
        return self._accel_max

    @functools.cached_property
    def _accel_max(self) -> F64:
        a0, a1 = self.accel_ends_mps2()
        return np.asarray(np.maximum(_norm(a0), _norm(a1)), dtype=np.float64)

    def speed_max_mps(self) -> F64:
        """Largest speed per interval (exact), shape (N, K−1)."""
        m0, c, d = self._cd()
        return _quadratic_norm_max(m0, 2 * c, 3 * d, SPEED_TOL_MPS * self.dt_s) / self.dt_s

    def yaw_rate_max_radps(self) -> F64:
        """Largest |yaw rate| per interval (exact), shape (N, K−1)."""
        psi, r = self.heading_rad, self.yaw_rate_radps * self.dt_s
        delta = psi[:, 1:] - psi[:, :-1]
        r0, r1 = r[:, :-1], r[:, 1:]
        c, d = 3 * delta - 2 * r0 - r1, r0 + r1 - 2 * delta
        return _quadratic_abs_max(r0, 2 * c, 3 * d) / self.dt_s

    def chord_speed_mps(self) -> F64:
        """Straight-line speed over each interval [m/s], shape (N, K−1): what tells a jump from speeding."""
        return _norm(np.diff(self.pos_m, axis=1)) / self.dt_s

    def jumps(self, max_speed_mps: float) -> npt.NDArray[np.bool_]:
        """Intervals whose chord alone is faster than TELEPORT_FACTOR × the limit: discontinuities."""
        return np.asarray(self.chord_speed_mps() > max_speed_mps * TELEPORT_FACTOR)

    def bow_m(self) -> F64:
        """How far each interval's curve can stray from its chord [m], shape (N, K−1)."""
        return self.accel_max_mps2() * self.dt_s**2 / 8.0

    def thrust_ratio(self, vessel: VesselConstants) -> F64:
        """Per interval, an upper bound of (force needed) / (force the X-drive gives that way), (N, K−1).

        Three rungs, each a true upper bound and each tighter than the last: a cheap bound from the
        interval's exact top speed and acceleration against the X-drive's weakest direction; the check at
        THRUST_SUBSTEPS sub-samples; the same at FINE_SUBSTEPS, whose padding is 1/8 as wide. Branch and
        bound: an interval climbs a rung only while its bound could break the limit or beat the worst value
        found on the rung above, so the maximum and every verdict are those of the finest rung."""
        out = self._cheap_thrust(vessel)
        for substeps in (THRUST_SUBSTEPS, FINE_SUBSTEPS):
            out = self._refine(
                out, functools.partial(Curves._thrust_ratio_tiled, vessel=vessel, substeps=substeps)
            )
        return out

    def _refine(self, bound: F64, finer: Callable[[Curves], F64]) -> F64:
        """Replace bounds by finer ones, largest first, until no remaining bound could change the maximum
        or a verdict against 1."""
        out = bound.copy()
        done = np.zeros(out.shape, dtype=bool)
        best = 0.0
        first = True
        while True:
            todo = ~done & (out > min(best, 1.0))
            if first:
                todo &= out >= 0.9 * out.max(initial=0.0)
                first = False
            if not todo.any():
                return out
            rows, cols = np.nonzero(todo)
            out[rows, cols] = finer(self._segments(rows, cols))[:, 0]
            done |= todo
            best = max(best, float(out[done].max(initial=0.0)))

    def _cheap_thrust(self, vessel: VesselConstants) -> F64:
        """m·|a|max + drag(|v|max) over the weakest-direction force: a true upper bound, loose but cheap."""
        a, v = self.accel_max_mps2(), self.speed_max_mps()
        drag = (vessel.linear_damping_nspm + vessel.quadratic_damping_ns2pm2 * v) * v
        return np.asarray((vessel.effective_mass_kg * a + drag) / _capacity_floor(vessel), dtype=np.float64)

    def _segments(self, rows: npt.NDArray[np.intp], cols: npt.NDArray[np.intp]) -> Curves:
        """Intervals (rows[m], cols[m]) as a fleet of one-interval curves."""
        return self._take((rows[:, None], np.stack([cols, cols + 1], axis=1)))

    def _thrust_ratio_tiled(self, vessel: VesselConstants, substeps: int) -> F64:
        """_thrust_ratio in tiles of vessels × intervals, so no sub-sampled array grows large."""
        n, k = self.n_vessels, self.n_intervals
        out = np.zeros((n, k))
        tile = max(TILE * THRUST_SUBSTEPS // substeps, 1)
        rows = max(1, min(n, tile // max(k, 1)))
        cols = max(1, tile // rows)
        for r in range(0, n, rows):
            for c in range(0, k, cols):
                hi = min(c + cols, k)
                out[r : r + rows, c:hi] = self._tile(r, r + rows, c, hi + 1)._thrust_ratio(vessel, substeps)
        return out

    def _tile(self, r0: int, r1: int, k0: int, k1: int) -> Curves:
        """Vessels r0..r1−1 over knots k0..k1−1."""
        return self._take((slice(r0, r1), slice(k0, k1)))

    def _take(self, index: tuple[slice, slice] | tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]) -> Curves:
        """The same index into every array: a sub-fleet, a stretch of time, or picked intervals."""
        return Curves(
            self.dt_s,
            self.pos_m[index],
            self.vel_mps[index],
            self.heading_rad[index],
            self.yaw_rate_radps[index],
        )

    def _thrust_ratio(self, vessel: VesselConstants, substeps: int) -> F64:
        f = np.linspace(0.0, 1.0, substeps + 1)
        h = self.dt_s / substeps
        m0, c, d = self._cd()
        dt = self.dt_s
        # East and north apart, each (N, K, S): the hypot and products then run on contiguous arrays.
        vx, vy = (
            (m0[..., i, None] + 2 * c[..., i, None] * f + 3 * d[..., i, None] * f * f) / dt for i in (0, 1)
        )
        ax, ay = ((2 * c[..., i, None] + 6 * d[..., i, None] * f) / dt**2 for i in (0, 1))
        c_l, c_q = vessel.linear_damping_nspm, vessel.quadratic_damping_ns2pm2
        drag = c_l + c_q * np.hypot(vx, vy)
        fx, fy = vessel.effective_mass_kg * ax + drag * vx, vessel.effective_mass_kg * ay + drag * vy
        need = np.hypot(fx, fy)
        # The force's direction in the body frame, as a unit vector (zero where no force is needed).
        psi = self._heading_at(f)
        cos_psi, sin_psi = np.cos(psi), np.sin(psi)
        forward = _safe_ratio(fx * cos_psi + fy * sin_psi, need)
        left = _safe_ratio(fy * cos_psi - fx * sin_psi, need)
        cap = vessel.force_capacity_along_n(forward, left)
        # |dF/dt| ≤ m·|jerk| + (c_l + 2·c_q·|v|)·|a| on the interval (jerk is constant on it) [N/s]
        jerk = (_norm(6 * d) / dt**3)[..., None]
        a_max, v_max = self.accel_max_mps2()[..., None], self.speed_max_mps()[..., None]
        need_rate = vessel.effective_mass_kg * jerk + (c_l + 2 * c_q * v_max) * a_max
        turn = need_rate / np.maximum(need, 1e-6) + np.abs(self._yaw_at(f))  # |dθ/dt| bound [rad/s]
        floor = _capacity_floor(vessel)
        slope = 2.0 * vessel.thruster_max_n * math.sqrt(2.0)  # |d capacity / dθ| bound [N/rad]
        need_hi = need + need_rate * h / 2
        cap_lo = np.maximum(floor, cap - slope * turn * h / 2)
        return np.asarray((need_hi / cap_lo).max(axis=2), dtype=np.float64)

    def _heading_at(self, f: F64) -> F64:
        psi, r = self.heading_rad, self.yaw_rate_radps * self.dt_s
        p0, p1, r0, r1 = psi[:, :-1, None], psi[:, 1:, None], r[:, :-1, None], r[:, 1:, None]
        f2, f3 = f * f, f * f * f
        return np.asarray(
            (2 * f3 - 3 * f2 + 1) * p0 + (f3 - 2 * f2 + f) * r0 + (3 * f2 - 2 * f3) * p1 + (f3 - f2) * r1,
            dtype=np.float64,
        )

    def _yaw_at(self, f: F64) -> F64:
        psi, r = self.heading_rad, self.yaw_rate_radps * self.dt_s
        delta = (psi[:, 1:] - psi[:, :-1])[..., None]
        r0, r1 = r[:, :-1, None], r[:, 1:, None]
        c, d = 3 * delta - 2 * r0 - r1, r0 + r1 - 2 * delta
        return np.asarray((r0 + 2 * c * f + 3 * d * f * f) / self.dt_s, dtype=np.float64)

    def close_pairs(self, radius_m: float) -> tuple[I64, I64, I64, F64]:
        """Pairs that may come within radius_m on interval k, with a lower bound of their closest approach
        on the curves over it [m]: (i, j, k, lower)."""
        i, j, k, dist = chord_pairs(self.pos_m, radius_m)
        if self.n_intervals == 0:
            return i, j, k, dist
        bow = self.bow_m()
        return i, j, k, dist - bow[i, k] - bow[j, k]

    def nearest_pairs(self, radius_m: float) -> tuple[I64, I64, I64, F64]:
        """close_pairs, widening the search until some pair shows up (so the real closest approach is
        reported even when every pair is far apart)."""
        i, j, k, low = self.close_pairs(radius_m)
        for _ in range(4):
            if len(low) or self.n_vessels < 2:
                break
            radius_m *= 3
            i, j, k, low = self.close_pairs(radius_m)
        return i, j, k, low


@dataclass(frozen=True)
class Measured:
    """Per-interval maxima on the flown curve, and the near pairs' closest-approach lower bounds."""

    speed_mps: F64
    """(N, K−1)"""
    accel_mps2: F64
    """(N, K−1)"""
    yaw_rate_radps: F64
    """(N, K−1)"""
    thrust_ratio: F64 | None
    """(N, K−1), when the vessel's constants are known"""
    pairs: tuple[I64, I64, I64, F64]
    """(i, j, k, lower bound of the distance over interval k [m])"""
    dt_s: float


def measure(curves: Curves, vessel: VesselConstants | None = None, near_m: float = NEAR_M) -> Measured:
    """Everything a verdict or a summary needs, computed once."""
    return Measured(
        speed_mps=curves.speed_max_mps(),
        accel_mps2=curves.accel_max_mps2(),
        yaw_rate_radps=curves.yaw_rate_max_radps(),
        thrust_ratio=None if vessel is None else curves.thrust_ratio(vessel),
        pairs=curves.nearest_pairs(near_m),
        dt_s=curves.dt_s,
    )


def figures(
    curves: Curves, vessel_ids: list[str], vessel: VesselConstants | None = None, near_m: float = NEAR_M
) -> FlightFigures:
    """A show's max speed, acceleration, yaw rate, thrust ratio and closest approach, on the flown curve."""
    return summarize(measure(curves, vessel, near_m), vessel_ids)


def summarize(m: Measured, vessel_ids: list[str]) -> FlightFigures:
    speed, accel = m.speed_mps, m.accel_mps2
    i, j, k, low = m.pairs
    per_min = np.full(len(vessel_ids), np.inf)
    if len(low):
        np.minimum.at(per_min, i, low)
        np.minimum.at(per_min, j, low)
    worst = int(np.argmin(low)) if len(low) else None
    per_vessel = [
        VesselFigures(
            vessel_id=vid,
            max_speed_mps=float(speed[n].max(initial=0.0)),
            max_accel_mps2=float(accel[n].max(initial=0.0)),
            min_separation_m=float(per_min[n]) if np.isfinite(per_min[n]) else None,
        )
        for n, vid in enumerate(vessel_ids)
    ]
    return FlightFigures(
        max_speed_mps=float(speed.max(initial=0.0)),
        max_accel_mps2=float(accel.max(initial=0.0)),
        max_yaw_rate_radps=float(m.yaw_rate_radps.max(initial=0.0)),
        max_thrust_ratio=None if m.thrust_ratio is None else float(m.thrust_ratio.max(initial=0.0)),
        min_separation_m=None if worst is None else float(low[worst]),
        closest_vessels=[] if worst is None else [vessel_ids[int(i[worst])], vessel_ids[int(j[worst])]],
        closest_time_s=None if worst is None else float(k[worst] * m.dt_s),
        per_vessel=per_vessel,
    )


class Verdict(WowModel):
    """Whether a show is one the boats can fly, by the limits in its header, and why not."""

    ok: bool
    figures: FlightFigures
    problems: list[str] = Field(default_factory=list, max_length=100)


def verdict(show: Show, max_problems: int = 20) -> Verdict:
    """Check a decoded show on its flown curve against the limits it carries (the defaults when it carries
    none): speed (jumps too), thrust, yaw rate and separation. The show area is the planner's to check."""
    lim = show.header.limits or ShowLimits()
    curves = Curves.of(show)
    m = measure(curves, lim.vessel, near_m=max(NEAR_M, 2 * lim.separation_m))
    ids = show.vessel_ids
    chord, jump = curves.chord_speed_mps(), curves.jumps(lim.max_speed_mps)
    problems: list[str] = []
    tests: list[tuple[str, F64, float, str, npt.NDArray[np.bool_] | None]] = [
        ("jump", chord, lim.max_speed_mps * TELEPORT_FACTOR, "m/s", jump),
        ("speed", m.speed_mps, lim.max_speed_mps, "m/s", None),
        ("yaw rate", m.yaw_rate_radps, lim.max_yaw_rate_radps, "rad/s", None),
    ]
    if m.thrust_ratio is not None:
        tests.append(("thrust", m.thrust_ratio, 1.0, "× available", None))
    for name, values, limit, unit, mask in tests:
        over = values > limit * (1 + 1e-6) if mask is None else mask
        problems += _worst(name, values, over, limit, unit, ids, curves.dt_s)
    i, j, k, low = m.pairs
    close = low < lim.separation_m - 1e-9
    if close.any():
        w = int(np.argmin(np.where(close, low, np.inf)))
        problems.append(
            f"separation: {ids[int(i[w])]} and {ids[int(j[w])]} come within {low[w]:.3g} m "
            f"(limit {lim.separation_m:.3g} m) at {k[w] * curves.dt_s:.1f} s; "
            f"{int(close.sum())} intervals of pairs too close"
        )
    return Verdict(ok=not problems, figures=summarize(m, ids), problems=problems[:max_problems])


def _worst(
    name: str,
    values: F64,
    over: npt.NDArray[np.bool_],
    limit: float,
    unit: str,
    ids: list[str],
    dt_s: float,
) -> list[str]:
    """One line per vessel that breaks a limit: its worst value and when."""
    out = []
    for n in np.flatnonzero(over.any(axis=1)):
        k = int(np.argmax(np.where(over[n], values[n], -np.inf)))
        out.append(
            f"{name}: {ids[n]} reaches {values[n, k]:.3g} {unit} (limit {limit:.3g}) at {k * dt_s:.1f} s"
        )
    return out


def _norm(v: F64) -> F64:
    return np.asarray(np.hypot(v[..., 0], v[..., 1]), dtype=np.float64)


def _quadratic_norm_max(a: F64, b: F64, c: F64, tol: float) -> F64:
    """max over f ∈ [0, 1] of |a + b·f + c·f²| for vectors (..., 2), never below it and at most tol above:
    the Bézier hull bounds it (its control points' largest norm), the ends are attained; where the two
    are more than tol apart, the interior maximum is found exactly, at a real root in (0, 1) of
    d/df |·|², a cubic, as companion-matrix eigenvalues. Smooth motion rarely needs the roots."""
    ends = np.maximum(_norm(a), _norm(a + b + c))
    hull = np.maximum(ends, _norm(a + b / 2))  # the quadratic Bézier's middle control point
    out = hull.copy()
    todo = np.nonzero(hull > ends + tol)
    if len(todo[0]) == 0:
        return out
    pa, pb, pc = a[todo], b[todo], c[todo]
    q3, q2, q1, q0 = 2 * _dot(pc, pc), 3 * _dot(pb, pc), 2 * _dot(pa, pc) + _dot(pb, pb), _dot(pa, pb)
    best = ends[todo]
    cubic = q3 > 1e-24
    if cubic.any():
        comp = np.zeros((int(cubic.sum()), 3, 3))
        lead = q3[cubic]
        comp[:, 0, 0], comp[:, 0, 1], comp[:, 0, 2] = -q2[cubic] / lead, -q1[cubic] / lead, -q0[cubic] / lead
        comp[:, 1, 0] = comp[:, 2, 1] = 1.0
        roots = np.linalg.eigvals(comp)
        f = np.clip(roots.real, 0.0, 1.0)
        ff = f[..., None]
        val = _norm(pa[cubic, None] + pb[cubic, None] * ff + pc[cubic, None] * ff * ff)
        best[cubic] = np.maximum(best[cubic], val.max(axis=1))
    # Where c ≈ 0 the velocity is linear in f and its norm is convex: the ends already hold the max.
    out[todo] = np.minimum(best, hull[todo])
    return out


def _capacity_floor(vessel: VesselConstants) -> float:
    """The X-drive's force in its weakest direction [N] (a fine sweep of body angles)."""
    return float(vessel.force_capacity_n(np.linspace(0.0, 2 * math.pi, 1441)).min())


def _safe_ratio(num: F64, den: F64) -> F64:
    """num / den, 0 where den is 0 (divided, not multiplied by 1/den, which overflows for subnormals)."""
    return np.asarray(np.divide(num, den, out=np.zeros_like(num), where=den > 0), dtype=np.float64)


def _dot(u: F64, v: F64) -> F64:
    return np.asarray(np.einsum("pc,pc->p", u, v), dtype=np.float64)


def _quadratic_abs_max(a: F64, b: F64, c: F64) -> F64:
    """max over f ∈ [0, 1] of |a + b·f + c·f²| for scalars."""
    ends = np.maximum(np.abs(a), np.abs(a + b + c))
    safe = np.where(np.abs(c) > 1e-15, c, 1.0)
    f = np.clip(-b / (2 * safe), 0.0, 1.0)
    mid = np.where(np.abs(c) > 1e-15, np.abs(a + b * f + c * f * f), 0.0)
    return np.asarray(np.maximum(ends, mid), dtype=np.float64)
