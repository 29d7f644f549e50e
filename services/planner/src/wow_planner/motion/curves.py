"""Evaluate keyframe curves at many times at once."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from wow_proto.curves import Curve, Easing

F64 = npt.NDArray[np.float64]


def _ease(u: F64, easing: Easing) -> F64:
    match easing:
        case "step":
            return np.zeros_like(u)
        case "linear":
            return u
        case "smoothstep":
            return u * u * (3 - 2 * u)
        case "ease-in":
            return u * u
        case "ease-out":
            return 1 - (1 - u) * (1 - u)
    raise ValueError(f"unknown easing {easing!r}")


def evaluate(curve: Curve, t_s: npt.ArrayLike) -> F64:
    """Curve value at clip-relative times t_s [s]; constant before the first and after the last keyframe."""
    t = np.asarray(t_s, dtype=np.float64)
    keys = curve.keyframes
    times = np.array([k.t_s for k in keys])
    values = np.array([k.value for k in keys])
    out = np.full(t.shape, values[0])
    if len(keys) == 1:
        return out
    seg = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(keys) - 2)
    span = np.maximum(times[seg + 1] - times[seg], 1e-12)
    u = np.clip((t - times[seg]) / span, 0.0, 1.0)
    for i, key in enumerate(keys[:-1]):
        mask = seg == i
        if np.any(mask):
            out[mask] = values[i] + (values[i + 1] - values[i]) * _ease(u[mask], key.easing)
    out[t >= times[-1]] = values[-1]
    return out


def param_series(static: float, curve: Curve | None, t_s: npt.ArrayLike) -> F64:
    """A parameter over time: its curve when animated, else its static value."""
    t = np.asarray(t_s, dtype=np.float64)
    return evaluate(curve, t) if curve is not None else np.full(t.shape, float(static))
