"""A compiled show as .vviz, the drone-show format Finale 3D imports, so pyro can be scripted against it.

Positions go at the show's motion rate and colours at its light rate, one vehicle per vessel, in the format's
delta encoding (a still stretch is one step with its ``dt``). The format is for visualisation, so it carries
one light: the same zone choice as the .skyc export. The jets become event tags (``JetOn`` with the height
in the tag id, ``JetOff``), the format's way of marking a discrete effect; VVIZ payloads are lights and pyro
only, and a water jet is neither.

Deltas are taken between positions rounded to 0.1 mm, so summing them rebuilds each position to that
rounding, however long the show.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from wow_proto.lights import colour_runs
from wow_proto.show_sampler import Show
from wow_proto.vviz import (
    AgentDescription,
    ColorStep,
    EventTag,
    GlobalReferenceFrame,
    LightPayload,
    Performance,
    Rgb01,
    TraversalStep,
    VvizShow,
)

from wow_planner.interop.skyc_export import ZoneChoice, light_colors

F64 = npt.NDArray[np.float64]
QUANTUM_M = 1e-4
"""Positions are rounded to this before deltas are taken [m]."""
QUANTUM_DEG = 1e-3
"""Headings are rounded to this [deg]."""
JET_ON_COLOR = Rgb01(r=0.55, g=0.85, b=1.0)


@dataclass(frozen=True)
class VvizExport:
    raw: bytes
    show: VvizShow
    steps: int
    """Traversal steps over the fleet [1]."""


def compass_deg(heading_rad: F64) -> F64:
    """ENU heading (counter-clockwise from East) [rad] → clockwise from North [deg]."""
    return np.asarray(90.0 - np.degrees(heading_rad), dtype=np.float64)


def export_vviz(show: Show, *, zone: ZoneChoice = "waterline", name: str | None = None) -> VvizExport:
    h = show.header
    performances, tags, steps = [], [], 0
    for k, vid in enumerate(show.vessel_ids):
        perf = Performance(
            id=k,
            agent_description=_agent(show, vid),
            payload_description=[_light(show, vid, zone)],
        )
        steps += len(perf.agent_description.agent_traversal)
        performances.append(perf)
        tags += _jet_tags(show, vid)
    spec = VvizShow(
        performance_name=name,
        global_reference_frame=GlobalReferenceFrame(
            lat=h.origin.lat_deg, lon=h.origin.lon_deg, alt=h.origin.alt_m
        ),
        default_position_rate=h.motion_rate_hz,
        default_color_rate=h.light_rate_hz,
        event_tags=sorted(tags, key=lambda e: e.time),
        performances=performances,
    )
    raw = json.dumps(spec.dump(), separators=(",", ":"), allow_nan=False).encode()
    return VvizExport(raw, spec, steps)


def _agent(show: Show, vid: str) -> AgentDescription:
    m = show.motion_samples(vid)
    east = np.round(m["x_m"] / QUANTUM_M) * QUANTUM_M
    north = np.round(m["y_m"] / QUANTUM_M) * QUANTUM_M
    head = np.round(compass_deg(m["heading_rad"]) / QUANTUM_DEG) * QUANTUM_DEG
    return AgentDescription(
        home_x=float(east[0]),
        home_y=0.0,
        home_z=float(north[0]),
        home_h=float(head[0]),
        airframe="way-of-water boat",
        agent_traversal=_steps(
            np.diff(east), np.diff(north), np.diff(head), 1.0 / show.header.motion_rate_hz
        ),
    )


def _steps(dx: F64, dz: F64, dh: F64, period_s: float) -> list[TraversalStep]:
    """One step per sample, a still run folded into one step that waits its whole length."""
    out: list[TraversalStep] = []
    still = 0
    for k in range(len(dx)):
        if dx[k] == 0 and dz[k] == 0 and dh[k] == 0:
            still += 1
            continue
        if still:
            out.append(TraversalStep(dx=0.0, dy=0.0, dz=0.0, dh=0.0, dt=round(still * period_s, 6)))
            still = 0
        out.append(
            TraversalStep(
                dx=round(float(dx[k]), 4), dy=0.0, dz=round(float(dz[k]), 4), dh=round(float(dh[k]), 3)
            )
        )
    if still:
        out.append(TraversalStep(dx=0.0, dy=0.0, dz=0.0, dh=0.0, dt=round(still * period_s, 6)))
    return out


def _light(show: Show, vid: str, zone: ZoneChoice) -> LightPayload:
    rgb = light_colors(show.light_samples(vid), zone)
    starts, ends = colour_runs(rgb)
    actions = [
        ColorStep(
            r=int(rgb[a, 0]), g=int(rgb[a, 1]), b=int(rgb[a, 2]), frames=int(b - a) if b - a > 1 else None
        )
        for a, b in zip(starts, ends, strict=True)
    ]
    return LightPayload(color_type="RGB", source_type="Ring", payload_actions=actions)


def _jet_tags(show: Show, vid: str) -> list[EventTag]:
    height, valve = show.jet_samples(vid)
    rate = show.header.jet_rate_hz
    on = valve.astype(bool)
    edges = np.flatnonzero(on[1:] != on[:-1]) + 1
    if on[0]:
        edges = np.concatenate([[0], edges])
    return [
        EventTag(
            time=round(k / rate, 4), tag_type="JetOn", tag_id=f"{vid} {height[k]:.1f} m", color=JET_ON_COLOR
        )
        if on[k]
        else EventTag(time=round(k / rate, 4), tag_type="JetOff", tag_id=vid)
        for k in edges
    ]
