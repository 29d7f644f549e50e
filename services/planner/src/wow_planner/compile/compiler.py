"""The show compiler: a project document plus the analysed audio becomes a show file and its validation.

Deterministic: every random choice is seeded by the document, times come from fixed grids, the show id is
derived from the project, and the show file is canonical JSON, so the same inputs give the same bytes.

Incremental: a ``Compiler`` keeps what it computed. Each clip is rendered over its own whole span (so a
smoothing stage or a phase never restarts at an arbitrary boundary) and cached under the hash of everything
the render reads; the motion plan and its validation are cached under the hash of the motion inputs. After
an edit, only clips whose inputs changed are rendered again, and the tracks are re-composited only over the
time the changed clips cover, old and new. The result equals a full compile because compositing is
pointwise in time (a test holds it to that).
"""

from __future__ import annotations

import hashlib
import json
import time
import uuid
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial

import numpy as np
import numpy.typing as npt
from wow_proto.clips import GradientEffect
from wow_proto.ids import vessel_ids as default_vessel_ids
from wow_proto.project import IntensityClip, JetClip, LightClip, Project
from wow_proto.rest import ValidationReport
from wow_proto.show import ShowFile, ShowHeader, ShowLimits
from wow_proto.show_codec import VesselArrays, build_show
from wow_proto.vessel import VesselConstants

from wow_planner.compile import jet as jet_track
from wow_planner.compile import lead
from wow_planner.compile import light as light_track
from wow_planner.compile.audio import AudioContext
from wow_planner.compile.envelope import envelope
from wow_planner.compile.motion import MotionPlan, plan_motion
from wow_planner.compile.shaping import fit_to_hull
from wow_planner.motion.limits import limits_for
from wow_planner.motion.trajectory import Trajectory, tangents
from wow_planner.motion.validate import validate

F64 = npt.NDArray[np.float64]
MOTION_HZ = 10.0
LIGHT_HZ = 25.0
"""Light sample rate [Hz]: strobes render up to 12.5 Hz; faster ones alias."""
JET_HZ = 10.0
COMPILER_VERSION = "wow-compiler 2"
SHOW_NAMESPACE = uuid.UUID("6f1c1d9e-3c1a-4f6e-9a55-77a1e0c0f201")
CACHE_CLIPS = 2048
CACHE_PROJECTS = 16


def _digest(*parts: object) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(p if isinstance(p, bytes) else json.dumps(p, sort_keys=True, default=str).encode())
        h.update(b"\x00")
    return h.hexdigest()


def _json(model: object) -> bytes:
    dump = getattr(model, "to_json_bytes", None)
    return dump() if callable(dump) else json.dumps(model).encode()


def grid(duration_s: float, rate_hz: float) -> F64:
    return np.arange(round(duration_s * rate_hz) + 1) / rate_hz


@dataclass
class CompileStats:
    clips_rendered: int = 0
    clips_cached: int = 0
    motion_cached: bool = False
    recomposited_s: float = 0.0
    """Show time re-composited [s]."""
    elapsed_s: float = 0.0


@dataclass
class Rendered:
    """Every track on its own grid, before packing into a show file."""

    plan: MotionPlan
    report: ValidationReport
    lights: npt.NDArray[np.uint8]
    """(T_light, n, 3 zones, rgbi) on the LIGHT_HZ grid."""
    heights_m: F64
    """Slew-limited jet heights (T_jet, n) [m] on the JET_HZ grid."""
    valve: npt.NDArray[np.bool_]
    stats: CompileStats
    warnings: list[str] = field(default_factory=list)

    _seen: tuple[F64, npt.NDArray[np.bool_]] | None = None

    def seen_jets(self) -> tuple[F64, npt.NDArray[np.bool_]]:
        """The columns as the audience sees them: each at its height on its clip's first beat (the show
        sends the pump that much earlier, see compile.lead), not still rising. Computed once per render:
        every preview window of it reads the same."""
        if self._seen is None:
            self._seen = lead.anticipate_slew(self.heights_m, self.valve, JET_HZ)
        return self._seen


@dataclass
class CompileResult:
    show: ShowFile
    report: ValidationReport
    plan: MotionPlan
    stats: CompileStats
    warnings: list[str] = field(default_factory=list)


@dataclass
class _State:
    """The previous compile of one project, for incremental work."""

    key: str
    light_clips: dict[str, str]
    jet_clips: dict[str, str]
    light: npt.NDArray[np.uint8]
    jet_target: F64
    valve: npt.NDArray[np.bool_]
    jet_gain: F64
    heights_m: F64
    """The slew-limited jet heights [m], reused while no jet or jet-gain clip changed."""
    spans: dict[str, tuple[float, float]]
    """Where each clip was, so a moved clip also repaints where it used to be [s; show time]."""


class Compiler:
    def __init__(self, clock: Callable[[], float] = time.perf_counter) -> None:
        self.clock = clock
        self._renders: OrderedDict[str, tuple[F64, ...]] = OrderedDict()
        self._plans: OrderedDict[str, tuple[MotionPlan, ValidationReport]] = OrderedDict()
        self._state: OrderedDict[str, _State] = OrderedDict()

    # ---- entry ------------------------------------------------------------------------------------
    def compile(self, project: Project, audio: AudioContext, *, incremental: bool = True) -> CompileResult:
        t0 = self.clock()
        r = self.render(project, audio, incremental=incremental)
        lights, heights, valve = lead.advance_effects(
            r.lights, r.heights_m, r.valve, _ids(project), project.fleet.effects, LIGHT_HZ, JET_HZ
        )
        show = self._assemble(project, audio, r.plan, lights, heights, valve)
        r.stats.elapsed_s = self.clock() - t0
        return CompileResult(show, r.report, r.plan, r.stats, r.warnings)

    def render(self, project: Project, audio: AudioContext, *, incremental: bool = True) -> Rendered:
        """All tracks as arrays (what previews read); incremental against this project's last render."""
        t0 = self.clock()
        stats = CompileStats()
        n = project.fleet.vessel_count
        plan, report = self._motion(project, audio, stats)
        t_light = grid(project.duration_s, LIGHT_HZ)
        t_jet = grid(project.duration_s, JET_HZ)
        tracks = project.tracks
        base = _digest(n, project.duration_s, audio.fingerprint)
        prev = self._state.get(project.id) if incremental else None
        if prev is not None and prev.key != base:
            prev = None
        light_keys = {c.id: self._light_key(c, base, plan) for c in tracks.light}
        jet_keys = {c.id: _digest(base, _json(c)) for c in tracks.jet}
        gain_keys = {c.id: _digest(base, _json(c)) for c in tracks.intensity}
        lights = self._lights(project, audio, plan, t_light, light_keys, gain_keys, prev, stats)
        jet_target, valve, jet_gain, jets_changed = self._jets(
            project, audio, t_jet, jet_keys, gain_keys, prev, stats
        )
        if prev is not None and not jets_changed:
            heights = prev.heights_m  # the slew limit runs over the whole show: skip it when nothing moved
        else:
            heights = jet_track.slew_limit(jet_target * jet_gain, 1.0 / JET_HZ)
        spans = {c.id: (c.start_s, c.end_s) for c in tracks.all_clips()}
        self._state[project.id] = _State(
            base,
            light_keys | gain_keys,
            jet_keys | gain_keys,
            lights,
            jet_target,
            valve,
            jet_gain,
            heights,
            spans,
        )
        self._state.move_to_end(project.id)
        while len(self._state) > CACHE_PROJECTS:  # a planner serves many projects; keep the recent ones
            self._state.popitem(last=False)
        stats.elapsed_s = self.clock() - t0
        return Rendered(plan, report, lights, heights, valve, stats, list(plan.warnings))

    # ---- motion ------------------------------------------------------------------------------------
    def _motion(
        self, project: Project, audio: AudioContext, stats: CompileStats
    ) -> tuple[MotionPlan, ValidationReport]:
        tracks = project.tracks
        reads_audio = any(c.params.modulators for c in tracks.motion)
        key = _digest(
            [_json(c) for c in tracks.motion],
            [_json(c) for c in tracks.transition],
            _json(project.fleet),
            project.duration_s,
            audio.fingerprint if reads_audio else "",
        )
        hit = self._plans.get(key)
        if hit is not None:
            stats.motion_cached = True
            self._plans.move_to_end(key)
            return hit
        t = grid(project.duration_s, MOTION_HZ)
        plan = plan_motion(tracks.motion, tracks.transition, project.fleet, t, audio)
        _fly(plan, project.fleet.vessel)
        ids = _ids(project)
        traj = Trajectory(t, plan.pos_m, plan.heading_rad, plan.vel_mps, plan.yaw_rate_radps)
        report = validate(traj, limits_for(project.fleet), ids, plan.spans)
        self._plans[key] = (plan, report)
        while len(self._plans) > 8:
            self._plans.popitem(last=False)
        plan.key = key
        return plan, report

    # ---- lights ------------------------------------------------------------------------------------
    def _light_key(self, clip: LightClip, base: str, plan: MotionPlan) -> str:
        moves = isinstance(clip.params.effect, GradientEffect) and clip.params.effect.by != "index"
        return _digest(base, _json(clip), plan.key if moves else "")

    def _render(self, key: str, fn: Callable[[], tuple[F64, ...]], stats: CompileStats) -> tuple[F64, ...]:
        hit = self._renders.get(key)
        if hit is not None:
            stats.clips_cached += 1
            self._renders.move_to_end(key)
            return hit
        stats.clips_rendered += 1
        out = fn()
        self._renders[key] = out
        while len(self._renders) > CACHE_CLIPS:
            self._renders.popitem(last=False)
        return out

    def _lights(
        self,
        project: Project,
        audio: AudioContext,
        plan: MotionPlan,
        t: F64,
        keys: dict[str, str],
        gain_keys: dict[str, str],
        prev: _State | None,
        stats: CompileStats,
    ) -> npt.NDArray[np.uint8]:
        n = project.fleet.vessel_count
        light_clips = [c for c in project.tracks.light if not c.muted]
        gains = [c for c in project.tracks.intensity if not c.muted and c.params.target in ("light", "both")]
        renders = {
            c.id: self._render(keys[c.id], partial(_span_render, c, t, n, plan), stats) for c in light_clips
        }
        envs = {
            c.id: self._render(gain_keys[c.id], partial(_envelope_render, c, t, n, audio), stats)
            for c in gains
        }
        spans = _changed_spans(prev, prev.light_clips if prev else None, keys | gain_keys, project)
        out = (
            prev.light.copy()
            if prev is not None and spans is not None
            else np.zeros((len(t), n, 3, 4), np.uint8)
        )
        for lo, hi in spans if spans is not None else [(0.0, project.duration_s + 1.0)]:
            sel = np.flatnonzero((t >= lo - 1e-9) & (t <= hi + 1e-9))
            if len(sel):
                stats.recomposited_s += len(sel) / LIGHT_HZ
                out[sel] = _composite_lights(light_clips, gains, renders, envs, t, sel, n)
        return out

    # ---- jet ---------------------------------------------------------------------------------------
    def _jets(
        self,
        project: Project,
        audio: AudioContext,
        t: F64,
        keys: dict[str, str],
        gain_keys: dict[str, str],
        prev: _State | None,
        stats: CompileStats,
    ) -> tuple[F64, npt.NDArray[np.bool_], F64, bool]:
        """Jet target, valve and gain; and whether anything differs from the previous render."""
        n = project.fleet.vessel_count
        clips = [c for c in project.tracks.jet if not c.muted]
        gains = [c for c in project.tracks.intensity if not c.muted and c.params.target in ("jet", "both")]
        envs = {
            c.id: self._render(gain_keys[c.id] + ":jet", partial(_envelope_render, c, t, n, audio), stats)
            for c in gains
        }
        renders = {c.id: self._render(keys[c.id], partial(_jet_render, c, t), stats) for c in clips}
        spans = _changed_spans(prev, prev.jet_clips if prev else None, keys | gain_keys, project)
        if prev is not None and spans == []:
            return prev.jet_target, prev.valve, prev.jet_gain, False
        if prev is not None and spans is not None:
            target, valve, gain = prev.jet_target.copy(), prev.valve.copy(), prev.jet_gain.copy()
        else:
            target, valve, gain = np.zeros((len(t), n)), np.zeros((len(t), n), np.bool_), np.ones((len(t), n))
            spans = [(0.0, project.duration_s + 1.0)]
        for lo, hi in spans:
            sel = np.flatnonzero((t >= lo - 1e-9) & (t <= hi + 1e-9))
            if len(sel):
                target[sel], valve[sel] = _composite_jets(clips, renders, sel, n)
                gain[sel] = _gain(gains, envs, t, sel, n)
        return target, valve, gain, True

    # ---- show --------------------------------------------------------------------------------------
    def _assemble(
        self,
        project: Project,
        audio: AudioContext,
        plan: MotionPlan,
        lights: npt.NDArray[np.uint8],
        heights: F64,
        valve: npt.NDArray[np.bool_],
    ) -> ShowFile:
        ids = _ids(project)
        assert plan.vel_mps is not None
        assert plan.yaw_rate_radps is not None
        vel, yaw = plan.vel_mps, plan.yaw_rate_radps
        header = ShowHeader(
            show_id=str(
                uuid.uuid5(SHOW_NAMESPACE, f"{project.id}:{_digest(_json(project), audio.fingerprint)}")
            ),
            vessel_ids=ids,
            origin=project.fleet.origin,
            area=project.fleet.area,
            duration_s=project.duration_s,
            motion_rate_hz=MOTION_HZ,
            light_rate_hz=LIGHT_HZ,
            jet_rate_hz=JET_HZ,
            audio_hash=project.audio.audio_id if project.audio else None,
            project_id=project.id,
            compiler_version=COMPILER_VERSION,
            limits=ShowLimits(
                max_speed_mps=project.fleet.limits.max_speed_mps,
                max_yaw_rate_radps=project.fleet.limits.max_yaw_rate_radps,
                separation_m=project.fleet.separation_m,
                vessel=project.fleet.vessel,
            ),
        )
        tracks = [
            VesselArrays(
                vessel_id=vid,
                x_m=plan.pos_m[i, :, 0],
                y_m=plan.pos_m[i, :, 1],
                heading_rad=plan.heading_rad[i],
                vx_mps=vel[i, :, 0],
                vy_mps=vel[i, :, 1],
                yaw_rate_radps=yaw[i],
                lights_rgbi=lights[:, i],
                jet_height_m=heights[:, i],
                jet_on=valve[:, i],
            )
            for i, vid in enumerate(ids)
        ]
        return build_show(header, tracks)


def _fly(plan: MotionPlan, vessel: VesselConstants) -> None:
    """Blend the kinks the hull cannot fly and fix the tangents the show stores (see shaping)."""
    dt = 1.0 / MOTION_HZ
    pos, blended = fit_to_hull(plan.pos_m, plan.heading_rad, dt, vessel)
    # The show file stores float32: validate exactly what the vessel will read, not the float64 plan.
    plan.pos_m, plan.heading_rad = _stored(pos), _stored(plan.heading_rad)
    plan.vel_mps = _stored(tangents(plan.pos_m, dt))
    plan.yaw_rate_radps = _stored(tangents(plan.heading_rad, dt))
    if blended:
        plan.warnings.append(f"blended {blended} velocity steps so the hull can fly them (≤ 1.8 s each)")


def _stored(values: F64) -> F64:
    """Values as the show file will hold them (float32), back in float64."""
    return np.asarray(values, dtype=np.float32).astype(np.float64)


def _ids(project: Project) -> list[str]:
    return default_vessel_ids(project.fleet.vessel_count)


def _span_render(clip: LightClip, t: F64, n: int, plan: MotionPlan) -> tuple[F64, ...]:
    inside = np.flatnonzero((t >= clip.start_s - 1e-9) & (t < clip.end_s - 1e-9))
    color, level = light_track.render_clip(clip, t[inside], n, plan.positions_at)
    return inside.astype(np.float64), color, level


def _jet_render(clip: JetClip, t: F64) -> tuple[F64, ...]:
    inside = np.flatnonzero((t >= clip.start_s - 1e-9) & (t < clip.end_s - 1e-9))
    h, on = jet_track.render_clip(clip, t[inside])
    return inside.astype(np.float64), h, on.astype(np.float64)


def _composite_jets(
    clips: Sequence[JetClip], renders: dict[str, tuple[F64, ...]], sel: npt.NDArray[np.intp], n: int
) -> tuple[F64, npt.NDArray[np.bool_]]:
    height = np.zeros((len(sel), n))
    valve = np.zeros((len(sel), n), dtype=np.bool_)
    for clip in sorted(clips, key=lambda c: (c.layer, c.start_s, c.id)):
        idx, h, on = renders[clip.id]
        rows, src = _overlap(sel, idx)
        height[rows] = h[src, None]
        valve[rows] = on[src, None] > 0.5
    return height, valve


def _envelope_render(clip: IntensityClip, t: F64, n: int, audio: AudioContext) -> tuple[F64, ...]:
    inside = np.flatnonzero((t >= clip.start_s - 1e-9) & (t < clip.end_s - 1e-9))
    return inside.astype(np.float64), envelope(clip.params, audio, t[inside], n)


def _changed_spans(
    prev: _State | None, before: dict[str, str] | None, now: dict[str, str], project: Project
) -> list[tuple[float, float]] | None:
    """Show-time spans touched by clips added, removed or changed since the last compile; None = all."""
    if prev is None or before is None:
        return None
    clips = {c.id: c for c in project.tracks.all_clips()}
    spans = []
    for cid in set(before) | set(now):
        if before.get(cid) == now.get(cid):
            continue
        if cid in clips:
            spans.append((clips[cid].start_s, clips[cid].end_s))
        if cid in prev.spans:
            spans.append(prev.spans[cid])
    return _union(spans)


def _union(spans: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Overlapping spans merged, so no time is re-composited twice."""
    out: list[tuple[float, float]] = []
    for lo, hi in sorted(spans):
        if out and lo <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def _composite_lights(
    clips: Sequence[LightClip],
    gains: Sequence[IntensityClip],
    renders: dict[str, tuple[F64, ...]],
    envs: dict[str, tuple[F64, ...]],
    t: F64,
    sel: npt.NDArray[np.intp],
    n: int,
) -> npt.NDArray[np.uint8]:
    color = np.zeros((len(sel), n, 3, 3))
    level = np.zeros((len(sel), n, 3))
    for clip in sorted(clips, key=lambda c: (c.layer, c.start_s, c.id)):
        idx, c, g = renders[clip.id]
        rows, src = _overlap(sel, idx)
        for zone in clip.params.zones:
            z = light_track.ZONE_INDEX[zone]
            color[rows, :, z] = c[src]
            level[rows, :, z] = g[src]
    for gain in sorted(gains, key=lambda c: (c.layer, c.start_s, c.id)):
        idx, e = envs[gain.id]
        rows, src = _overlap(sel, idx)
        for zone in gain.params.zones:
            level[rows, :, light_track.ZONE_INDEX[zone]] *= e[src]
    return light_track.to_rgbi(color, level)


def _gain(
    gains: Sequence[IntensityClip],
    envs: dict[str, tuple[F64, ...]],
    t: F64,
    sel: npt.NDArray[np.intp],
    n: int,
) -> F64:
    out = np.ones((len(sel), n))
    for clip in gains:
        idx, e = envs[clip.id]
        rows, src = _overlap(sel, idx)
        out[rows] *= e[src]
    return out


def _overlap(sel: npt.NDArray[np.intp], idx: F64) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """Rows of `sel` that a clip covers, and the matching rows of the clip's own render."""
    clip_idx = idx.astype(np.intp)
    if not len(clip_idx):
        return np.zeros(0, np.intp), np.zeros(0, np.intp)
    first = int(clip_idx[0])
    rows = np.flatnonzero((sel >= first) & (sel <= int(clip_idx[-1])))
    return rows, sel[rows] - first
