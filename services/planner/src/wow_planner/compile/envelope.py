"""Intensity envelopes: an audio source through a modulation chain, spread over the fleet by a pattern.

Arrays are (T, n): sample times by vessels, values in [0, 1]. A feature source gives every vessel the same
envelope; a trigger source becomes a pattern — jumping (each trigger lights the next vessel or group, or a
random one, which then decays exponentially), flash (everyone at peak, dimming just before each trigger), or
a plain envelope (every trigger a decaying pulse). The chain's stages run in order on the result.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from wow_proto.clips import (
    ClampStage,
    CurveStage,
    FeatureSource,
    FlashPattern,
    GainStage,
    GammaStage,
    GateStage,
    IntensityParams,
    InvertStage,
    JumpingPattern,
    ModStage,
    SmoothStage,
    TriggerSource,
)

from wow_planner.compile.audio import AudioContext

F64 = npt.NDArray[np.float64]
PULSE_DECAY_S = 0.25
"""Decay of a trigger's pulse when no pattern shapes it [s]."""


def envelope(params: IntensityParams, audio: AudioContext, t_s: F64, n: int) -> F64:
    """The clip's envelope (T, n) at show times t_s."""
    if isinstance(params.source, FeatureSource):
        base = np.repeat(audio.feature(params.source, t_s)[:, None], n, axis=1)
    else:
        base = pattern(params, audio.triggers(params.source), t_s, n)
    return np.clip(run_chain(params.chain, base, t_s), 0.0, 1.0)


def pattern(params: IntensityParams, triggers: F64, t_s: F64, n: int) -> F64:
    assert isinstance(params.source, TriggerSource)
    p = params.pattern
    if isinstance(p, JumpingPattern):
        return jumping(p, triggers, t_s, n)
    if isinstance(p, FlashPattern):
        return np.repeat(flash(p, triggers, t_s)[:, None], n, axis=1)
    return np.repeat(_decay(_last_before(triggers, t_s), t_s, PULSE_DECAY_S)[:, None], n, axis=1)


def _last_before(triggers: F64, t_s: F64) -> F64:
    """The latest trigger at or before each time (−inf when none yet)."""
    trig = np.sort(triggers)
    idx = np.searchsorted(trig, t_s + 1e-9, side="right") - 1
    out = np.full(t_s.shape, -np.inf)
    ok = idx >= 0
    out[ok] = trig[idx[ok]]
    return out


def _decay(since: F64, t_s: F64, tau_s: float) -> F64:
    with np.errstate(over="ignore"):
        return np.where(np.isfinite(since), np.exp(-(t_s - since) / tau_s), 0.0)


def jumping(p: JumpingPattern, triggers: F64, t_s: F64, n: int) -> F64:
    """Each trigger activates the next group (or a random one); each vessel decays from its last trigger."""
    trig = np.sort(triggers)
    group = min(p.group_size, n)
    if p.order == "sequential":
        chosen = [(np.arange(group) + k * group) % n for k in range(len(trig))]
    else:
        rng = np.random.default_rng(p.seed)
        chosen = [rng.choice(n, size=group, replace=False) for _ in range(len(trig))]
    last = np.full((len(t_s), n), -np.inf)
    half = (float(t_s[1] - t_s[0]) if len(t_s) > 1 else 0.0) / 2
    for when, vessels in zip(trig, chosen, strict=True):
        # The sample nearest the trigger is the activation, at full intensity: on the beat to half a sample.
        first = int(np.searchsorted(t_s, when - half + 1e-9))  # a tie goes to the later sample, never early
        if first < len(t_s):
            last[first:, vessels] = t_s[first]
    return np.where(np.isfinite(last), np.exp(-np.maximum(t_s[:, None] - last, 0.0) / p.decay_s), 0.0)


def flash(p: FlashPattern, triggers: F64, t_s: F64) -> F64:
    """1 at rest; a linear dim to (1 − depth) over the lead time before each trigger, back to 1 on it."""
    trig = np.sort(triggers)
    nxt = np.searchsorted(trig, t_s + 1e-9, side="left")
    out = np.ones(t_s.shape)
    has = nxt < len(trig)
    ahead = np.full(t_s.shape, np.inf)
    ahead[has] = trig[nxt[has]] - t_s[has]
    dimming = ahead < p.lead_s
    out[dimming] = 1.0 - p.dim_depth * (1.0 - ahead[dimming] / p.lead_s)
    return out


def run_chain(chain: list[ModStage], x: F64, t_s: F64) -> F64:
    for stage in chain:
        x = _stage(stage, x, t_s)
    return x


def _stage(stage: ModStage, x: F64, t_s: F64) -> F64:  # noqa: PLR0911 - one return per stage kind
    match stage:
        case GainStage():
            return x * stage.gain + stage.offset
        case ClampStage():
            return np.clip(x, stage.min, stage.max)
        case GammaStage():
            return np.power(np.clip(x, 0.0, None), stage.gamma)
        case CurveStage():
            xs, ys = zip(*sorted(stage.points), strict=True)
            return np.asarray(np.interp(x, xs, ys), dtype=np.float64)
        case SmoothStage():
            return attack_release(x, t_s, stage.attack_s, stage.release_s)
        case GateStage():
            above = x >= stage.threshold
            return np.where(above, 1.0 if stage.hard else x, 0.0)
        case InvertStage():
            return 1.0 - x
    raise ValueError(f"unknown stage {stage!r}")


def attack_release(x: F64, t_s: F64, attack_s: float, release_s: float) -> F64:
    """One-pole follower, faster up than down; rows are time, columns vessels."""
    dt = float(t_s[1] - t_s[0]) if len(t_s) > 1 else 1.0
    up = 1.0 - np.exp(-dt / attack_s) if attack_s > 0 else 1.0
    down = 1.0 - np.exp(-dt / release_s) if release_s > 0 else 1.0
    out = np.empty_like(x)
    y = x[0].copy()
    for k in range(len(x)):
        gain = np.where(x[k] > y, up, down)
        y = y + gain * (x[k] - y)
        out[k] = y
    return out
