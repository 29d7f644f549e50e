"""The motion track: formations from motion clips, joined by transitions, for every vessel over the show.

On the motion grid, the active motion clip at each time is the highest layer covering it (equal layers: the
later start). A run of one clip places its slots with ``sample_formation`` (audio-reactive modulators
included); which vessel takes which slot is fixed where the run begins — the identity for the first run,
then the LSAP assignment from where the vessels are, or the transition clip's own rule (manual keeps slot
order, pins fix pairs). Between runs, the vessels travel: along straight lines shaped by the transition
clip's profile, or along SCP-planned paths for mode "scp"; a gap with no transition clip gets the default
min-jerk LSAP move. Before the first run and after the last the fleet holds still.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from wow_proto.clips import FeatureSource, MotionModulator, TransitionParams
from wow_proto.geo import LOCAL_EXTENT_M
from wow_proto.project import FleetConfig, MotionClip, TransitionClip

from wow_planner.compile.audio import AudioContext
from wow_planner.compile.envelope import attack_release
from wow_planner.motion.assignment import assign
from wow_planner.motion.formation import sample_formation
from wow_planner.motion.limits import limits_for
from wow_planner.motion.profiles import ProfileError, progress
from wow_planner.motion.scp.config import ScpConfig
from wow_planner.motion.scp.solve import ScpError, plan_transition
from wow_planner.motion.transition import LineTransition
from wow_planner.motion.validate import ClipSpan

F64 = npt.NDArray[np.float64]
MOD_TARGET = {"scale": "scale_m", "rotation": "rotation_rad", "phase": "phase", "x": "x_m", "y": "y_m"}
DEFAULT_TRANSITION = TransitionParams()


@dataclass
class MotionPlan:
    t_s: F64
    """[s; show time], (K,)"""
    pos_m: F64
    """[m; local ENU], (n, K, 2)"""
    heading_rad: F64
    """[rad; ENU, unwrapped], (n, K)"""
    spans: list[ClipSpan] = field(default_factory=list)
    """Which clip shaped each stretch of time, for naming violations."""
    vel_mps: F64 | None = None
    """Tangents of the flown curve at the samples [m/s; local ENU], (n, K, 2): what the show stores."""
    yaw_rate_radps: F64 | None = None
    """Yaw-rate tangents [rad/s], (n, K)."""
    warnings: list[str] = field(default_factory=list)
    key: str = ""
    """Hash of everything the plan was made from (a cache key for what reads positions)."""

    def positions_at(self, t_s: F64) -> F64:
        """Positions (T, n, 2) at any show times, by linear interpolation of the plan."""
        idx = np.clip(np.searchsorted(self.t_s, t_s, side="right") - 1, 0, len(self.t_s) - 2)
        span = self.t_s[idx + 1] - self.t_s[idx]
        u = np.clip((t_s - self.t_s[idx]) / np.maximum(span, 1e-12), 0.0, 1.0)[None, :, None]
        a, b = self.pos_m[:, idx], self.pos_m[:, idx + 1]
        return np.transpose(a + (b - a) * u, (1, 0, 2))


@dataclass(frozen=True)
class _Run:
    clip: MotionClip
    first: int
    last: int
    """Inclusive sample indices."""


def active_runs(clips: Sequence[MotionClip], t_s: F64) -> list[_Run]:
    best = np.full(len(t_s), -1)
    rank = np.full(len(t_s), -np.inf)
    live = [c for c in clips if not c.muted]
    for i, c in enumerate(live):
        score = c.layer * 1e6 + c.start_s
        covers = (t_s >= c.start_s - 1e-9) & (t_s <= c.end_s + 1e-9) & (score > rank)
        best[covers], rank[covers] = i, score
    runs: list[_Run] = []
    k = 0
    while k < len(t_s):
        if best[k] < 0:
            k += 1
            continue
        j = k
        while j + 1 < len(t_s) and best[j + 1] == best[k]:
            j += 1
        runs.append(_Run(live[best[k]], k, j))
        k = j + 1
    return runs


def modulation(clip: MotionClip, rel_s: F64, audio: AudioContext) -> dict[str, F64]:
    out: dict[str, F64] = {}
    for m in clip.params.modulators:
        out[MOD_TARGET[m.target]] = out.get(MOD_TARGET[m.target], 0.0) + _modulator(
            m, rel_s + clip.start_s, audio
        )
    return out


def _modulator(m: MotionModulator, t_s: F64, audio: AudioContext) -> F64:
    if isinstance(m.source, FeatureSource):
        raw = audio.feature(m.source, t_s)
    else:  # each trigger steps the parameter by depth: rotation stepping on beats, a phase walk on onsets
        raw = np.searchsorted(np.sort(audio.triggers(m.source)), t_s + 1e-9, side="right").astype(float)
    # Two poles, not one: a one-pole follower jumps in velocity at every beat, which no hull can follow.
    half = m.smoothing_s / 2
    smooth = raw[:, None]
    for _ in range(2):
        smooth = attack_release(smooth, t_s, half, half)
    return m.depth * smooth[:, 0]


class UnplayableProjectError(ValueError):
    """A project whose motion cannot be flown at all (positions not finite, or absurdly far away)."""


def _playable(pos_m: F64, clip_id: str) -> None:
    with np.errstate(invalid="ignore", over="ignore"):
        far = float(np.max(np.abs(pos_m), initial=0.0))
    if np.isfinite(far) and far <= LOCAL_EXTENT_M:
        return
    where = f"{far:.3g} m from the origin" if np.isfinite(far) else "at positions that are not numbers"
    raise UnplayableProjectError(
        f"motion clip {clip_id} places vessels {where} (at most {LOCAL_EXTENT_M:.0f} m allowed): "
        "check its position, size, curves and modulators"
    )


def plan_motion(
    clips: Sequence[MotionClip],
    transitions: Sequence[TransitionClip],
    fleet: FleetConfig,
    t_s: F64,
    audio: AudioContext,
) -> MotionPlan:
    n = fleet.vessel_count
    pos = np.zeros((n, len(t_s), 2))
    head = np.full((n, len(t_s)), np.pi / 2)
    plan = MotionPlan(t_s, pos, head)
    runs = active_runs(clips, t_s)
    if not runs:
        with np.errstate(over="ignore", invalid="ignore"):
            _default_grid(plan, fleet)
        _playable(plan.pos_m, "(none: the resting grid)")
        return plan
    vessel_slot = np.arange(n)
    prev: _Run | None = None
    for run in runs:
        rel = t_s[run.first : run.last + 1] - run.clip.start_s
        f = sample_formation(run.clip.params, n, rel, modulation=modulation(run.clip, rel, audio))
        _playable(f.pos_m, run.clip.id)
        if prev is not None:
            vessel_slot = _join(plan, prev, run, f.pos_m[:, 0], f.heading_rad[:, 0], transitions, fleet)
        pos[:, run.first : run.last + 1] = f.pos_m[vessel_slot]
        head[:, run.first : run.last + 1] = f.heading_rad[vessel_slot]
        plan.spans.append(ClipSpan(float(t_s[run.first]), float(t_s[run.last]), run.clip.id))
        prev = run
    first, last = runs[0], runs[-1]
    pos[:, : first.first] = pos[:, first.first : first.first + 1]
    head[:, : first.first] = head[:, first.first : first.first + 1]
    pos[:, last.last + 1 :] = pos[:, last.last : last.last + 1]
    head[:, last.last + 1 :] = head[:, last.last : last.last + 1]
    plan.heading_rad = np.unwrap(head, axis=1)
    return plan


def _default_grid(plan: MotionPlan, fleet: FleetConfig) -> None:
    """No motion clips: the fleet rests in a grid at the area's centre, one separation and a half apart."""
    n = fleet.vessel_count
    cols = int(np.ceil(np.sqrt(n)))
    gap = 1.5 * fleet.separation_m + 1.0
    ij = np.array([(k % cols, k // cols) for k in range(n)], dtype=np.float64)
    centre = np.asarray(fleet.area.as_xy()).mean(axis=0)
    slots = centre + (ij - ij.mean(axis=0)) * gap
    plan.pos_m[:] = slots[:, None, :]


def _transition_for(transitions: Sequence[TransitionClip], t0: float, t1: float) -> TransitionClip | None:
    live = [c for c in transitions if not c.muted and c.start_s < t1 + 1e-9 and c.end_s > t0 - 1e-9]
    return max(live, key=lambda c: (c.layer, c.start_s), default=None)


def _join(
    plan: MotionPlan,
    prev: _Run,
    run: _Run,
    slots_start: F64,
    heading_start: F64,
    transitions: Sequence[TransitionClip],
    fleet: FleetConfig,
) -> npt.NDArray[np.intp]:
    """Assign vessels to the new run's slots and fill the gap between the runs; returns vessel → slot."""
    a, b = prev.last, run.first
    t = plan.t_s
    start = plan.pos_m[:, a].copy()
    clip = _transition_for(transitions, float(t[a]), float(t[b]))
    params = clip.params if clip is not None else DEFAULT_TRANSITION
    target = _targets(params, start, slots_start, fleet, plan)
    if b - a < 2:
        return target
    end = slots_start[target]
    duration = float(t[b] - t[a])
    rel = t[a : b + 1] - t[a]
    name = clip.id if clip else "(default)"
    path = _scp_path(start, end, duration, rel, fleet, plan, name) if params.mode == "scp" else None
    if path is None:
        try:
            line = LineTransition(start, end, duration, params.profile, params.smoothness, params.stagger_s)
        except ProfileError as exc:  # e.g. a stagger longer than the clip: say so, move without it
            plan.warnings.append(f"transition {name}: {exc}; moving without stagger")
            line = LineTransition(start, end, duration, params.profile, params.smoothness)
        path = line.sample(rel)
    plan.pos_m[:, a : b + 1] = path
    h0 = plan.heading_rad[:, a]
    dh = np.remainder(heading_start[target] - h0 + np.pi, 2 * np.pi) - np.pi
    s = progress(rel / duration, params.profile, params.smoothness)
    plan.heading_rad[:, a : b + 1] = h0[:, None] + dh[:, None] * s[None, :]
    if clip is not None:
        plan.spans.append(ClipSpan(float(t[a]), float(t[b]), clip.id))
    return target


def _scp_path(
    start: F64, end: F64, duration: float, rel: F64, fleet: FleetConfig, plan: MotionPlan, name: str
) -> F64 | None:
    """SCP-planned paths on the motion grid, or None (with a warning) when SCP cannot plan this move."""
    lim = limits_for(fleet)
    cfg = ScpConfig(r_safe_m=fleet.separation_m, v_max_mps=lim.max_speed_mps, a_max_mps2=lim.max_accel_mps2)
    try:
        res = plan_transition(start, end, duration, cfg, out_rate_hz=1.0 / float(rel[1] - rel[0]))
    except ScpError as exc:
        plan.warnings.append(f"transition {name}: SCP cannot plan it ({exc}); straight lines instead")
        return None
    if not res.verified:
        plan.warnings.append(f"transition {name}: the SCP plan did not verify; see the validation")
    path = res.trajectory.pos_m
    if path.shape[1] < len(rel):
        path = np.concatenate([path, np.repeat(path[:, -1:], len(rel) - path.shape[1], axis=1)], axis=1)
    return np.asarray(path[:, : len(rel)], dtype=np.float64)


def _targets(
    params: TransitionParams, start: F64, slots: F64, fleet: FleetConfig, plan: MotionPlan
) -> npt.NDArray[np.intp]:
    """vessel → slot of the next formation."""
    n = len(start)
    pins = [(p.from_slot, p.to_slot) for p in params.pins if p.from_slot < n and p.to_slot < n]
    if params.mode == "manual":
        target = np.arange(n)
        for a, b in pins:
            other = int(np.flatnonzero(target == b)[0])
            target[other], target[a] = target[a], b
        return target
    result = assign(start, slots, fleet.separation_m, pins)
    if result.warning:
        plan.warnings.append(result.warning)
    return result.target
