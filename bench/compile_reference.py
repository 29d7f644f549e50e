"""The straightforward show compiler: sample by sample, vessel by vessel, clip by clip, in plain Python.

It renders the light and jet tracks the way a first version would (the motion plan and validation are
shared with ours, so the comparison is about the payload tracks and the packing). It gives the same values
for the effects it covers (solid, fade, strobe, pulse, rainbow, gradient by index), enough for the benchmark
project, which uses only those.
"""

from __future__ import annotations

import colorsys
import math

import numpy as np
from wow_planner.compile.audio import AudioContext
from wow_planner.compile.compiler import JET_HZ, LIGHT_HZ, MOTION_HZ, grid
from wow_planner.compile.light import rgb
from wow_planner.compile.motion import plan_motion
from wow_proto.clips import FadeEffect, GradientEffect, PulseEffect, RainbowEffect, SolidEffect, StrobeEffect
from wow_proto.ids import vessel_ids
from wow_proto.project import LightClip, Project
from wow_proto.show import ShowHeader
from wow_proto.show_codec import VesselArrays, build_show, encode_show

Rgb = tuple[float, float, float]


def _pixel(clip: LightClip, t: float, i: int, n: int) -> tuple[Rgb, float]:
    e, rel, base = clip.params.effect, t - clip.start_s, clip.params.intensity
    if isinstance(e, SolidEffect):
        return _tuple(rgb(e.color)), base
    if isinstance(e, FadeEffect):
        u = min(max(rel / clip.duration_s, 0.0), 1.0)
        return _tuple((1 - u) * rgb(e.from_color) + u * rgb(e.to_color)), base
    if isinstance(e, StrobeEffect):
        return _tuple(rgb(e.color)), base * float((rel * e.rate_hz) % 1.0 < e.duty)
    if isinstance(e, PulseEffect):
        return _tuple(rgb(e.color)), base * (
            e.floor + (1 - e.floor) * 0.5 * (1 + math.cos(2 * math.pi * rel * e.rate_hz))
        )
    if isinstance(e, RainbowEffect):
        return colorsys.hsv_to_rgb((rel * e.speed_hz + e.spread * i / n) % 1.0, 1.0, 1.0), base
    if isinstance(e, GradientEffect):
        stops, key = [rgb(c) for c in e.colors], i / max(n - 1, 1)
        where = np.linspace(0, 1, len(stops))
        return _tuple(np.array([np.interp(key, where, [s[ch] for s in stops]) for ch in range(3)])), base
    raise ValueError(f"the reference does not render {e.kind}")


def _tuple(v: np.ndarray) -> Rgb:
    return float(v[0]), float(v[1]), float(v[2])


def compile_reference(project: Project) -> bytes:
    n = project.fleet.vessel_count
    t_m, t_l, t_j = (
        grid(project.duration_s, MOTION_HZ),
        grid(project.duration_s, LIGHT_HZ),
        grid(project.duration_s, JET_HZ),
    )
    plan = plan_motion(
        project.tracks.motion, project.tracks.transition, project.fleet, t_m, AudioContext.silence()
    )
    clips = sorted(project.tracks.light, key=lambda c: (c.layer, c.start_s, c.id))
    tracks = []
    for i, vid in enumerate(vessel_ids(n)):
        lights = np.zeros((len(t_l), 3, 4), dtype=np.uint8)
        for k, t in enumerate(t_l):
            for clip in clips:
                if clip.start_s <= t < clip.end_s:
                    color, level = _pixel(clip, float(t), i, n)
                    for zone in range(3):
                        lights[k, zone] = [round(c * 255) for c in color] + [round(level * 255)]
        jet = np.zeros(len(t_j))
        for k, t in enumerate(t_j):
            for jc in project.tracks.jet:
                if jc.start_s <= t < jc.end_s:
                    jet[k] = jc.params.height_m
        vel = np.gradient(plan.pos_m[i], 1 / MOTION_HZ, axis=0)
        tracks.append(
            VesselArrays(
                vid,
                plan.pos_m[i, :, 0],
                plan.pos_m[i, :, 1],
                plan.heading_rad[i],
                vel[:, 0],
                vel[:, 1],
                np.gradient(plan.heading_rad[i], 1 / MOTION_HZ),
                lights,
                jet,
                jet > 0,
            )
        )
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
