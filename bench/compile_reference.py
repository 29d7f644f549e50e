"""The reference show compiler: what a competent numpy user writes, vectorised over samples and vessels.

Each light clip is rendered for all its samples and all vessels at once (one array expression per effect),
clips are composited in layer order by masked assignment, the jet track by masks, and the show is then
validated with the sample-wise numpy validator (bench/validation_reference.py) before it is encoded, as
ours validates before it encodes. The motion plan is ours (`plan_motion`), shared: the comparison is about
rendering, validation and packing. It covers the effects the benchmark project uses (solid, fade, strobe,
pulse, rainbow, gradient by index) and raises on others.

What it leaves out against ours: the flown-curve validation (it checks the samples only), the actuator
lead times, audio-driven envelopes, and every cache (each compile starts from nothing, as ours does in a
full compile).
"""

from __future__ import annotations

import numpy as np
from matplotlib.colors import hsv_to_rgb
from wow_planner.compile.audio import AudioContext
from wow_planner.compile.compiler import JET_HZ, LIGHT_HZ, MOTION_HZ, grid
from wow_planner.compile.light import rgb
from wow_planner.compile.motion import plan_motion
from wow_planner.motion.limits import limits_for
from wow_proto.clips import FadeEffect, GradientEffect, PulseEffect, RainbowEffect, SolidEffect, StrobeEffect
from wow_proto.ids import vessel_ids
from wow_proto.project import LightClip, Project
from wow_proto.show import ShowHeader
from wow_proto.show_codec import VesselArrays, build_show, encode_show

from bench.validation_reference import reference_validate


class InvalidShowError(ValueError):
    """The reference's own validator found breaches: it did not produce a show."""


def render_clip(clip: LightClip, t: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(colour (n, T, 3) in 0–1, level (n, T)) of one clip over the samples t [s; show time]."""
    e, rel, base = clip.params.effect, t - clip.start_s, clip.params.intensity
    ones = np.ones((n, len(t)))
    if isinstance(e, SolidEffect):
        return np.broadcast_to(rgb(e.color), (n, len(t), 3)), base * ones
    if isinstance(e, FadeEffect):
        u = np.clip(rel / clip.duration_s, 0.0, 1.0)[:, None]
        color = (1 - u) * rgb(e.from_color) + u * rgb(e.to_color)
        return np.broadcast_to(color, (n, len(t), 3)), base * ones
    if isinstance(e, StrobeEffect):
        on = ((rel * e.rate_hz) % 1.0 < e.duty).astype(np.float64)
        return np.broadcast_to(rgb(e.color), (n, len(t), 3)), base * on * ones
    if isinstance(e, PulseEffect):
        level = e.floor + (1 - e.floor) * 0.5 * (1 + np.cos(2 * np.pi * rel * e.rate_hz))
        return np.broadcast_to(rgb(e.color), (n, len(t), 3)), base * level * ones
    if isinstance(e, RainbowEffect):
        hue = (rel[None, :] * e.speed_hz + e.spread * np.arange(n)[:, None] / n) % 1.0
        hsv = np.stack([hue, np.ones_like(hue), np.ones_like(hue)], axis=-1)
        return hsv_to_rgb(hsv), base * ones
    if isinstance(e, GradientEffect):
        stops = np.array([rgb(c) for c in e.colors])
        key = np.arange(n) / max(n - 1, 1)
        where = np.linspace(0, 1, len(stops))
        per_vessel = np.stack([np.interp(key, where, stops[:, ch]) for ch in range(3)], axis=-1)
        return np.broadcast_to(per_vessel[:, None, :], (n, len(t), 3)), base * ones
    raise ValueError(f"the reference does not render {e.kind}")


def render_lights(project: Project, t: np.ndarray) -> np.ndarray:
    """(n, T, 3 zones, r g b i) uint8, clips composited in layer order (a later one covers an earlier)."""
    n = project.fleet.vessel_count
    lights = np.zeros((n, len(t), 3, 4), dtype=np.uint8)
    for clip in sorted(project.tracks.light, key=lambda c: (c.layer, c.start_s, c.id)):
        lo, hi = np.searchsorted(t, [clip.start_s, clip.end_s])  # a clip covers [start, end): one slice
        if hi <= lo:
            continue
        color, level = render_clip(clip, t[lo:hi], n)
        lights[:, lo:hi, :, :3] = np.round(color * 255).astype(np.uint8)[:, :, None, :]
        lights[:, lo:hi, :, 3] = np.round(level * 255).astype(np.uint8)[:, :, None]
    return lights


def compile_reference(project: Project) -> bytes:
    n = project.fleet.vessel_count
    t_m, t_l, t_j = (grid(project.duration_s, hz) for hz in (MOTION_HZ, LIGHT_HZ, JET_HZ))
    plan = plan_motion(
        project.tracks.motion, project.tracks.transition, project.fleet, t_m, AudioContext.silence()
    )
    breaches = reference_validate(plan.pos_m, plan.heading_rad, 1 / MOTION_HZ, limits_for(project.fleet))
    if breaches:
        raise InvalidShowError(f"{breaches} breaches")
    lights = render_lights(project, t_l)
    jet = np.zeros(len(t_j))
    for jc in project.tracks.jet:
        jet[(t_j >= jc.start_s) & (t_j < jc.end_s)] = jc.params.height_m
    vel = np.gradient(plan.pos_m, 1 / MOTION_HZ, axis=1)
    yaw = np.gradient(plan.heading_rad, 1 / MOTION_HZ, axis=1)
    tracks = [
        VesselArrays(
            vid,
            plan.pos_m[i, :, 0],
            plan.pos_m[i, :, 1],
            plan.heading_rad[i],
            vel[i, :, 0],
            vel[i, :, 1],
            yaw[i],
            lights[i],
            jet,
            jet > 0,
        )
        for i, vid in enumerate(vessel_ids(n))
    ]
    header = ShowHeader(
        show_id="00000000-0000-4000-8000-0000000000be",
        vessel_ids=vessel_ids(n),
        origin=project.fleet.origin,
        area=project.fleet.area,
        duration_s=project.duration_s,
        motion_rate_hz=MOTION_HZ,
        light_rate_hz=LIGHT_HZ,
        jet_rate_hz=JET_HZ,
    )
    return encode_show(build_show(header, tracks))
