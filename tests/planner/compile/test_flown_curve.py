"""A show the validator passes stays within its limits on the curve the boats fly.

Random projects are compiled; the show file is read back and its curve is sampled at 137 Hz (off the 10 Hz
grid) by this test's own routine: scipy's CubicHermiteSpline through the stored samples and tangents, with
speed, acceleration, thrust (m·a plus drag against the X-drive's capacity in that body direction), yaw rate
and every pair's distance evaluated there. None of the validator's code is used for the check.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicHermiteSpline
from wow_planner.compile.audio import AudioContext
from wow_planner.compile.compiler import Compiler
from wow_proto.flight import Curves, figures
from wow_proto.project import Project
from wow_proto.show_codec import decode_show, encode_show, unpack
from wow_proto.show_sampler import Show
from wow_proto.vessel import VesselConstants

from tests.support.projects import clip, project

F64 = npt.NDArray[np.float64]
RATE_HZ = 137.0
DURATION_S = 50.0
SHAPES = ["circle", "line", "polygon", "star", "grid", "spiral", "heart", "figure-eight", "ellipse", "arc"]
PROFILES = ["linear", "smoothstep", "min-jerk", "trapezoid"]


@st.composite
def projects(draw: st.DrawFn) -> Project:
    """2–7 vessels, 50 s: two or three formations (some turning or sliding along their path) joined by
    9–15 s transitions of every profile and smoothness."""
    n = draw(st.integers(2, 7))
    parts = draw(st.integers(2, 3))
    gaps = [draw(st.floats(9.0, 15.0)) for _ in range(parts - 1)]
    hold = (DURATION_S - sum(gaps)) / parts
    motion, transitions, start = [], [], 0.0
    for k in range(parts):
        end = start + hold
        params: dict[str, object] = {
            "shape": {"kind": draw(st.sampled_from(SHAPES))},
            "scale_m": draw(st.floats(3.0 * math.sqrt(n), 16.0)),
            "x_m": draw(st.floats(-4.0, 4.0)),
            "y_m": draw(st.floats(-3.0, 3.0)),
        }
        spin, slide = draw(st.floats(-0.04, 0.04)), draw(st.floats(-0.006, 0.006))
        params["curves"] = {
            "rotation_rad": _ramp(0.0, spin * hold, hold),
            "phase": _ramp(0.0, slide * hold, hold),
        }
        motion.append(clip(f"m{k}", start, hold, params))
        if k < parts - 1:
            shape = {"profile": draw(st.sampled_from(PROFILES)), "smoothness": draw(st.floats(0.0, 1.0))}
            transitions.append(clip(f"t{k}", end, gaps[k], {"mode": "lsap", **shape}))
            end += gaps[k]
        start = end
    return project(n, duration_s=DURATION_S, motion=motion, transition=transitions)


def _ramp(v0: float, v1: float, duration_s: float) -> dict[str, object]:
    return {"keyframes": [{"t_s": 0.0, "value": v0}, {"t_s": duration_s, "value": v1}]}


def flown(raw: bytes) -> tuple[F64, F64, F64, F64, F64]:
    """Sampled at RATE_HZ on the stored curve: times, positions (N, T, 2), velocity, acceleration and
    heading (N, T), by scipy's own Hermite spline."""
    show = decode_show(raw)
    rate = show.header.motion_rate_hz
    n = len(unpack(show.vessels[0].x_m))
    knots = np.arange(n) / rate
    t = np.arange(0.0, knots[-1], 1.0 / RATE_HZ)
    pos, vel, acc, head = [], [], [], []
    for track in show.vessels:
        xy = np.stack([unpack(track.x_m), unpack(track.y_m)], axis=1).astype(np.float64)
        dxy = np.stack([unpack(track.vx_mps), unpack(track.vy_mps)], axis=1).astype(np.float64)
        spline = CubicHermiteSpline(knots, xy, dxy)
        pos.append(spline(t))
        vel.append(spline(t, 1))
        acc.append(spline(t, 2))
        psi = CubicHermiteSpline(
            knots,
            unpack(track.heading_rad).astype(np.float64),
            unpack(track.yaw_rate_radps).astype(np.float64),
        )
        head.append(np.stack([psi(t), psi(t, 1)], axis=-1))
    return t, np.stack(pos), np.stack(vel), np.stack(acc), np.stack(head)


def thrust_excess(vel: F64, acc: F64, heading: F64, hull: VesselConstants) -> F64:
    """Force needed over force available in that body direction, at each sample."""
    speed = np.hypot(vel[..., 0], vel[..., 1])[..., None]
    force = (
        hull.effective_mass_kg * acc
        + (hull.linear_damping_nspm + hull.quadratic_damping_ns2pm2 * speed) * vel
    )
    angle = np.arctan2(force[..., 1], force[..., 0]) - heading
    return np.asarray(np.hypot(force[..., 0], force[..., 1]) / hull.force_capacity_n(angle))


def closest(pos: F64) -> float:
    d = pos[:, None] - pos[None, :]
    dist = np.hypot(d[..., 0], d[..., 1])
    dist[np.arange(len(pos)), np.arange(len(pos))] = np.inf
    return float(dist.min())


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(projects())
def test_a_valid_show_breaks_no_limit_on_the_flown_curve(proj: Project) -> None:
    result = Compiler().compile(proj, AudioContext.silence())
    report = result.report
    raw = encode_show(result.show)
    _, pos, vel, acc, head = flown(raw)
    fleet, hull = proj.fleet, proj.fleet.vessel
    speed = np.hypot(vel[..., 0], vel[..., 1])
    assert report.max_speed_mps is not None and speed.max() <= report.max_speed_mps * (1 + 1e-5) + 1e-6
    accel = np.hypot(acc[..., 0], acc[..., 1])
    assert report.max_accel_mps2 is not None and accel.max() <= report.max_accel_mps2 * (1 + 1e-5) + 1e-6
    gap = closest(pos)
    assert report.min_separation_m is not None and gap >= report.min_separation_m - 1e-6
    if not report.ok:
        return
    assert speed.max() <= fleet.limits.max_speed_mps * (1 + 1e-6)
    assert thrust_excess(vel, acc, head[..., 0], hull).max() <= 1 + 1e-6
    assert np.abs(head[..., 1]).max() <= fleet.limits.max_yaw_rate_radps * (1 + 1e-6)
    assert gap >= fleet.separation_m - 1e-6


def test_random_projects_reach_valid_and_invalid_shows_so_the_property_means_something() -> None:
    """The strategy must reach valid shows, or the property above checks nothing."""
    found = []

    @settings(max_examples=25, deadline=None, database=None, derandomize=True)
    @given(projects())
    def collect(proj: Project) -> None:
        found.append(Compiler().compile(proj, AudioContext.silence()).report.ok)

    collect()
    assert sum(found) >= len(found) // 5 and not all(found), found  # both kinds, a fair share valid


def test_the_figures_of_a_show_file_are_the_compile_report_s() -> None:
    proj = project(4, duration_s=24.0)
    result = Compiler().compile(proj, AudioContext.silence())
    curves = Curves.of(Show(result.show))
    again = figures(curves, result.show.header.vessel_ids, proj.fleet.vessel)
    assert result.report.figures is not None
    assert again.model_dump() == result.report.figures.model_dump()
