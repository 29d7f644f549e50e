"""The light track: every light clip rendered onto the fleet's three zones, layer over layer.

Arrays: colour (T, n, 3 zones, 3 rgb) and intensity (T, n, 3 zones), floats in [0, 1], on the light sample
grid. A clip paints only its zones and its time span; where clips overlap, the higher layer wins (at equal
layers, the later start). Effects whose look depends on where the vessels are (gradient by x, y or path)
read the planned positions at the same times. Intensity clips then multiply what the light clips painted.
"""

from __future__ import annotations

import colorsys
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
from wow_proto.clips import (
    ALL_ZONES,
    FadeEffect,
    GradientEffect,
    LightParams,
    PulseEffect,
    RainbowEffect,
    SolidEffect,
    SparkleEffect,
    StrobeEffect,
)
from wow_proto.curves import Curve
from wow_proto.project import LightClip

from wow_planner.motion.curves import param_series

F64 = npt.NDArray[np.float64]
PositionsAt = Callable[[F64], F64]
"""Show times (T,) → planned positions (T, n, 2) [m; local ENU]."""
ZONE_INDEX = {z: i for i, z in enumerate(ALL_ZONES)}


def rgb(color: str) -> F64:
    return np.array([int(color[i : i + 2], 16) / 255.0 for i in (1, 3, 5)])


def _phase(rate: F64, dt_s: float) -> F64:
    """∫ rate dt from the clip start, so an animated rate bends the phase smoothly [cycles]."""
    return np.concatenate([[0.0], np.cumsum(rate[:-1]) * dt_s]) if len(rate) else rate


def render_clip(clip: LightClip, t_s: F64, n: int, positions_at: PositionsAt) -> tuple[F64, F64]:
    """One clip's colour (steps, n, 3) and intensity (T, n) at show times t_s inside the clip."""
    p: LightParams = clip.params
    rel = t_s - clip.start_s
    dt = float(t_s[1] - t_s[0]) if len(t_s) > 1 else 1.0
    curves = p.curves
    base = param_series(p.intensity, curves.get("intensity"), rel)
    color, gain = _effect(p, rel, dt, n, clip, positions_at, t_s)
    return color, np.clip(gain * base[:, None], 0.0, 1.0)


def _effect(  # noqa: PLR0911 - one return per effect of a closed union
    p: LightParams, rel: F64, dt: float, n: int, clip: LightClip, positions_at: PositionsAt, t_s: F64
) -> tuple[F64, F64]:
    e, curves, steps = p.effect, p.curves, len(rel)
    ones = np.ones((steps, n))
    match e:
        case SolidEffect():
            return np.broadcast_to(rgb(e.color), (steps, n, 3)).copy(), ones
        case FadeEffect():
            u = np.clip(rel / clip.duration_s, 0.0, 1.0)[:, None, None]
            return np.broadcast_to(
                (1 - u) * rgb(e.from_color) + u * rgb(e.to_color), (steps, n, 3)
            ).copy(), ones
        case GradientEffect():
            return _gradient(e, _gradient_key(e.by, n, positions_at, t_s)), ones
        case RainbowEffect():
            speed = param_series(e.speed_hz, curves.get("speed_hz"), rel)
            spread = param_series(e.spread, curves.get("spread"), rel)
            sign = 1.0 if e.direction == "forward" else -1.0
            hue = (sign * _phase(speed, dt)[:, None] + spread[:, None] * np.arange(n)[None, :] / n) % 1.0
            return _hsv(hue), ones
        case StrobeEffect():
            rate = param_series(e.rate_hz, curves.get("rate_hz"), rel)
            on = ((_phase(rate, dt) + 1e-9) % 1.0) < e.duty - 1e-9
            return np.broadcast_to(rgb(e.color), (steps, n, 3)).copy(), np.repeat(on[:, None], n, 1).astype(
                float
            )
        case PulseEffect():
            rate = param_series(e.rate_hz, curves.get("rate_hz"), rel)
            wave = e.floor + (1 - e.floor) * 0.5 * (1 + np.cos(2 * np.pi * _phase(rate, dt)))
            return np.broadcast_to(rgb(e.color), (steps, n, 3)).copy(), np.repeat(wave[:, None], n, 1)
        case SparkleEffect():
            return np.broadcast_to(rgb(e.color), (steps, n, 3)).copy(), _sparkle(e, rel, dt, n, curves)
    raise ValueError(f"unknown light effect {e!r}")


def _gradient_key(by: str, n: int, positions_at: PositionsAt, t_s: F64) -> F64:
    """Where each vessel sits on the gradient, (T, n) in [0, 1]."""
    if by == "index":
        return np.broadcast_to(np.arange(n) / max(n - 1, 1), (len(t_s), n)).copy()
    pos = positions_at(t_s)
    if by == "path":
        centre = pos.mean(axis=1, keepdims=True)
        d = pos - centre
        return np.asarray((np.arctan2(d[..., 1], d[..., 0]) / (2 * np.pi)) % 1.0, dtype=np.float64)
    axis = 0 if by == "x" else 1
    v = pos[..., axis]
    lo, hi = v.min(axis=1, keepdims=True), v.max(axis=1, keepdims=True)
    return np.asarray((v - lo) / np.maximum(hi - lo, 1e-9), dtype=np.float64)


def _gradient(e: GradientEffect, key: F64) -> F64:
    stops = np.array([rgb(c) for c in e.colors])
    where = np.linspace(0.0, 1.0, len(stops))
    return np.asarray(np.stack([np.interp(key, where, stops[:, ch]) for ch in range(3)], axis=-1), np.float64)


def _hsv(hue: F64) -> F64:
    """Fully saturated colours for hues in [0, 1)."""
    flat = hue.ravel()
    table = np.array([colorsys.hsv_to_rgb(h, 1.0, 1.0) for h in np.linspace(0, 1, 361)])
    idx = np.round(flat * 360).astype(int) % 361
    return np.asarray(table[idx].reshape((*hue.shape, 3)), dtype=np.float64)


def _sparkle(e: SparkleEffect, rel: F64, dt: float, n: int, curves: Mapping[Any, Curve]) -> F64:
    rate = param_series(e.rate_hz, curves.get("rate_hz"), rel)
    density = param_series(e.density, curves.get("density"), rel)
    period = np.floor(_phase(rate, dt)).astype(np.int64)
    out = np.zeros((len(rel), n))
    for k in np.unique(period):
        draw = np.random.default_rng([e.seed, int(k)]).random(n)  # reproducible per (seed, period)
        rows = period == k
        out[rows] = (draw[None, :] < density[rows, None]).astype(float)
    return out


def composite(clips: Sequence[LightClip], t_s: F64, n: int, positions_at: PositionsAt) -> tuple[F64, F64]:
    """The light track on times t_s: colour (T, n, 3, 3) and intensity (steps, n, 3); dark where no clip."""
    color = np.zeros((len(t_s), n, 3, 3))
    level = np.zeros((len(t_s), n, 3))
    for clip in sorted((c for c in clips if not c.muted), key=lambda c: (c.layer, c.start_s, c.id)):
        inside = (t_s >= clip.start_s - 1e-9) & (t_s < clip.end_s - 1e-9)
        if not inside.any():
            continue
        c, g = render_clip(clip, t_s[inside], n, positions_at)
        for zone in clip.params.zones:
            z = ZONE_INDEX[zone]
            color[inside, :, z] = c
            level[inside, :, z] = g
    return color, level


def to_rgbi(color: F64, level: F64) -> npt.NDArray[np.uint8]:
    """Pack colour and intensity into the show's (T, n, 3, 4) uint8 layout."""
    out = np.empty((*level.shape, 4), dtype=np.uint8)
    out[..., :3] = np.round(np.clip(color, 0, 1) * 255).astype(np.uint8)
    out[..., 3] = np.round(np.clip(level, 0, 1) * 255).astype(np.uint8)
    return out
