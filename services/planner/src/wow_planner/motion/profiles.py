"""Velocity profiles for transitions: progress s(τ) ∈ [0, 1] over normalised time τ ∈ [0, 1].

Non-linear profiles accelerate over a ramp, cruise, and decelerate over a mirrored ramp. ``smoothness``
sets the ramp's share of the duration (1 = no cruise at all); the profile sets the ramp's shape:
smoothstep velocity (continuous acceleration), minimum-jerk velocity (continuous jerk) or constant
acceleration (trapezoid).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
Profile = Literal["linear", "smoothstep", "min-jerk", "trapezoid"]
MIN_RAMP = 0.02


class ProfileError(ValueError):
    """The requested motion cannot be done within the acceleration limit."""


def _ramp_integral(u: F64, profile: Profile) -> F64:
    """∫₀ᵘ g, where g is the ramp's normalised velocity shape (g(0) = 0, g(1) = 1, ∫₀¹ g = ½)."""
    match profile:
        case "smoothstep":
            return u**3 - u**4 / 2
        case "min-jerk":
            return 2.5 * u**4 - 3 * u**5 + u**6
        case "trapezoid":
            return u * u / 2
    raise ProfileError(f"profile {profile!r} has no ramp")


def ramp_fraction(smoothness: float) -> float:
    return max(MIN_RAMP, min(0.5, smoothness / 2))


def trapezoid_ramp(distance_m: float, duration_s: float, accel_mps2: float) -> float:
    """Ramp fraction of a trapezoid that covers distance_m in duration_s at exactly accel_mps2."""
    if distance_m <= 0:
        return MIN_RAMP
    disc = duration_s**2 - 4 * distance_m / accel_mps2
    if disc < 0:
        need = 4 * distance_m / duration_s**2
        raise ProfileError(
            f"{distance_m:.2f} m in {duration_s:.2f} s needs {need:.3f} m/s² > {accel_mps2:.3f}"
        )
    t_ramp = (duration_s - math.sqrt(disc)) / 2
    return max(MIN_RAMP, min(0.5, t_ramp / duration_s))


def progress(tau: npt.ArrayLike, profile: Profile, smoothness: float = 0.5, ramp: float | None = None) -> F64:
    """s(τ) for τ ∈ [0, 1] (clamped outside)."""
    t = np.clip(np.asarray(tau, dtype=np.float64), 0.0, 1.0)
    if profile == "linear":
        return t
    r = ramp if ramp is not None else ramp_fraction(smoothness)
    v_cruise = 1.0 / (1.0 - r)
    up = v_cruise * r * _ramp_integral(np.minimum(t, r) / r, profile)
    cruise = v_cruise * np.clip(t - r, 0.0, 1.0 - 2 * r)
    down_u = np.clip((t - (1 - r)) / r, 0.0, 1.0)
    down = v_cruise * r * _ramp_down(down_u, profile)
    return np.clip(up + cruise + down, 0.0, 1.0)


def _ramp_down(u: F64, profile: Profile) -> F64:
    # The last ramp mirrors the first: its distance after fraction u is ∫ g over [1 − u, 1].
    return _ramp_integral(np.ones_like(u), profile) - _ramp_integral(1.0 - u, profile)


def peak_speed_factor(profile: Profile, smoothness: float = 0.5, ramp: float | None = None) -> float:
    """Peak ds/dτ: the peak speed is this times distance / duration."""
    if profile == "linear":
        return 1.0
    r = ramp if ramp is not None else ramp_fraction(smoothness)
    return 1.0 / (1.0 - r)
