"""Make the sampled motion a curve the hull can fly: tangents for the stored curve, and blended kinks.

A vessel flies the cubic Hermite through the stored samples and tangents (wow_proto.flight). The tangents
are those of the C² cubic spline through the samples, so acceleration is continuous along the curve and
the tangents carry no extra wiggle. A velocity step between two samples (a clip edge, a beat-stepped
rotation, a transition that starts moving at once) is a kink no smooth curve through the samples can fly:
the spline answers it with an acceleration spike well above the samples' own. Where the flown curve asks
more than the X-drive gives, the samples around the kink are replaced by a quintic blend that joins the
motion on either side with matching position, velocity and acceleration, widened until the curve fits.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from wow_proto.flight import Curves
from wow_proto.vessel import VesselConstants

from wow_planner.motion.trajectory import tangents

F64 = npt.NDArray[np.float64]
FIT = 0.9
"""Thrust ratio a blended stretch must come under, leaving room for the validator's padding [1]."""
HALF_WIDTHS = (2, 3, 5, 8, 12, 18)
"""Blend half-widths tried, in samples (0.2–1.8 s at 10 Hz) [1]."""
PASSES = 4


def curves(pos_m: F64, heading_rad: F64, dt_s: float) -> Curves:
    """The flown curves of sampled motion, with the tangents a compiled show stores."""
    return Curves(dt_s, pos_m, tangents(pos_m, dt_s), heading_rad, tangents(heading_rad, dt_s))


def fit_to_hull(pos_m: F64, heading_rad: F64, dt_s: float, vessel: VesselConstants) -> tuple[F64, int]:
    """Positions with every over-thrust kink blended away (as far as a blend of up to 1.8 s can), and how
    many kinks were blended. Only the stretches around a kink change."""
    pos = pos_m.copy()
    blended = 0
    rows = np.arange(pos.shape[0])
    for _ in range(PASSES):
        ratio = curves(pos[rows], heading_rad[rows], dt_s).thrust_ratio(vessel)
        bad = np.argwhere(ratio > 1.0)
        if len(bad) == 0:
            break
        changed = set()
        for n, k in _kinks(bad):
            if _blend_best(pos, heading_rad, int(rows[n]), k, dt_s, vessel):
                blended += 1
                changed.add(int(rows[n]))
        if not changed:
            break
        rows = np.array(sorted(changed))
    return pos, blended


def _kinks(bad: npt.NDArray[np.intp]) -> list[tuple[int, int]]:
    """One (vessel, interval) per run of neighbouring bad intervals of a vessel."""
    out: list[tuple[int, int]] = []
    for n, k in bad:
        if out and out[-1][0] == n and k - out[-1][1] <= 2:
            continue
        out.append((int(n), int(k)))
    return out


def _blend_best(pos: F64, heading: F64, n: int, k: int, dt_s: float, vessel: VesselConstants) -> bool:
    """Blend vessel n around interval k with the narrowest window that fits; False if none does."""
    samples = pos.shape[1]
    for w in HALF_WIDTHS:
        a, b = k - w, k + 1 + w
        if a < 2 or b > samples - 3:
            continue
        trial = pos[n : n + 1].copy()
        trial[0, a : b + 1] = _quintic(pos[n], a, b, dt_s)
        lo, hi = max(a - 6, 0), min(b + 7, samples)
        local = curves(trial[:, lo:hi], heading[n : n + 1, lo:hi], dt_s).thrust_ratio(vessel)
        if local[:, 3:-3].max(initial=0.0) <= FIT:
            pos[n] = trial[0]
            return True
    return False


def _quintic(p: F64, a: int, b: int, dt_s: float) -> F64:
    """Samples a..b of the quintic that leaves sample a and reaches sample b with the sampled motion's
    position, velocity and acceleration there (central differences), shape (b − a + 1, 2)."""
    span = (b - a) * dt_s
    v0, v1 = (p[a + 1] - p[a - 1]) / (2 * dt_s), (p[b + 1] - p[b - 1]) / (2 * dt_s)
    a0 = (p[a + 1] - 2 * p[a] + p[a - 1]) / dt_s**2
    a1 = (p[b + 1] - 2 * p[b] + p[b - 1]) / dt_s**2
    s = (np.arange(b - a + 1) / (b - a))[:, None]
    s2, s3, s4, s5 = s**2, s**3, s**4, s**5
    h0 = 1 - 10 * s3 + 15 * s4 - 6 * s5
    h1 = s - 6 * s3 + 8 * s4 - 3 * s5
    h2 = 0.5 * (s2 - 3 * s3 + 3 * s4 - s5)
    h3 = 10 * s3 - 15 * s4 + 6 * s5
    h4 = -4 * s3 + 7 * s4 - 3 * s5
    h5 = 0.5 * (s3 - 2 * s4 + s5)
    start = h0 * p[a] + h1 * span * v0 + h2 * span * span * a0
    end = h3 * p[b] + h4 * span * v1 + h5 * span * span * a1
    return np.asarray(start + end, dtype=np.float64)
