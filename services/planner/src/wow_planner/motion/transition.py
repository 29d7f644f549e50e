"""Straight-line transitions between two formations, shaped by a velocity profile.

With ``stagger_s`` > 0, vessel k (in start-slot order) starts k·stagger later and every vessel still arrives
at the clip's end, so staggered vessels travel faster. Staggering voids the LSAP clearance guarantee; the
certificate says what actually holds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from wow_planner.motion.profiles import Profile, ProfileError, progress, trapezoid_ramp

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class LineTransition:
    start_m: F64
    """Start positions by start slot [m; local ENU], shape (N, 2)."""
    end_m: F64
    """End positions by the same vessels [m; local ENU], shape (N, 2)."""
    duration_s: float
    profile: Profile = "min-jerk"
    smoothness: float = 0.5
    stagger_s: float = 0.0
    accel_limit_mps2: float | None = None
    """Used by the trapezoid profile to size its ramps."""

    def windows(self) -> tuple[F64, F64]:
        """Per-vessel (start offset, duration) [s]."""
        n = len(self.start_m)
        offset = np.arange(n, dtype=np.float64) * self.stagger_s
        dur = self.duration_s - offset
        if np.any(dur <= 0):
            raise ProfileError(
                f"stagger {self.stagger_s} s × {n} vessels exceeds the {self.duration_s} s clip"
            )
        return offset, dur

    def sample(self, t_s: npt.ArrayLike) -> F64:
        """Positions at clip-relative times, shape (N, T, 2)."""
        t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
        offset, dur = self.windows()
        ramps = [self._ramp(v, dur[v]) for v in range(len(offset))]
        if self.stagger_s == 0 and len(set(ramps)) <= 1:  # one shared profile: evaluate it once
            shared = progress(t / self.duration_s, self.profile, self.smoothness, ramps[0] if ramps else None)
            s = np.broadcast_to(shared, (len(offset), len(t)))
        else:
            tau = (t[None, :] - offset[:, None]) / dur[:, None]
            s = np.empty_like(tau)
            for v in range(len(offset)):
                s[v] = progress(tau[v], self.profile, self.smoothness, ramps[v])
        delta = self.end_m - self.start_m
        return self.start_m[:, None, :] + s[..., None] * delta[:, None, :]

    def _ramp(self, vessel: int, duration_s: float) -> float | None:
        if self.profile != "trapezoid" or self.accel_limit_mps2 is None:
            return None
        dist = float(np.hypot(*(self.end_m[vessel] - self.start_m[vessel])))
        return trapezoid_ramp(dist, duration_s, self.accel_limit_mps2)
