"""The jet track: nozzle height set-points and the laminar valve, per vessel, on the jet sample grid.

Jet clips paint height and valve over their span (higher layer wins); pulse opens the valve for a duty
fraction of each period. Intensity clips aimed at the jet scale the height. Last, the nozzle's slew limit:
the pump cannot change the column faster than ``JET_SLEW_MPS``, so the set-point is rate-limited (rising
and falling) and the show never asks the pump for what it cannot do.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from wow_proto.project import JetClip

from wow_planner.motion.curves import param_series

F64 = npt.NDArray[np.float64]
JET_SLEW_MPS = 4.0
"""Fastest change of the column height the pump manages [m/s]."""
JET_MAX_M = 6.0


def render_clip(clip: JetClip, t_s: F64) -> tuple[F64, npt.NDArray[np.bool_]]:
    """One clip's height [m] and valve over times t_s inside it (its whole span: pulse phase counts from the
    clip's start)."""
    p = clip.params
    rel = t_s - clip.start_s
    dt = float(t_s[1] - t_s[0]) if len(t_s) > 1 else 1.0
    h = np.clip(param_series(p.height_m, p.curves.get("height_m"), rel), 0.0, JET_MAX_M)
    if p.mode == "off":
        on = np.zeros(len(rel), dtype=np.bool_)
    elif p.mode == "pulse":
        rate = param_series(p.pulse_rate_hz, p.curves.get("pulse_rate_hz"), rel)
        phase = np.concatenate([[0.0], np.cumsum(rate[:-1]) * dt])
        on = ((phase + 1e-9) % 1.0) < p.pulse_duty - 1e-9
    else:
        on = np.ones(len(rel), dtype=np.bool_)
    return np.asarray(h, dtype=np.float64), on


def composite(clips: Sequence[JetClip], t_s: F64, n: int) -> tuple[F64, npt.NDArray[np.bool_]]:
    """Height targets (T, n) [m] and valve states (T, n) before slew limiting and intensity."""
    height = np.zeros((len(t_s), n))
    valve = np.zeros((len(t_s), n), dtype=np.bool_)
    for clip in sorted((c for c in clips if not c.muted), key=lambda c: (c.layer, c.start_s, c.id)):
        inside = (t_s >= clip.start_s - 1e-9) & (t_s < clip.end_s - 1e-9)
        if inside.any():
            h, on = render_clip(clip, t_s[inside])
            height[inside] = h[:, None]
            valve[inside] = on[:, None]
    return height, valve


def slew_limit(height: F64, dt_s: float, rate_mps: float = JET_SLEW_MPS, start: F64 | None = None) -> F64:
    """Rate-limit each vessel's height series (T, n) to ±rate_mps."""
    step = rate_mps * dt_s
    out = np.empty_like(height)
    h = np.zeros(height.shape[1]) if start is None else start.copy()
    for k in range(len(height)):
        h = h + np.clip(height[k] - h, -step, step)
        out[k] = h
    return out
