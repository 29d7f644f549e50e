"""Formations: exactly N points inside the bbox, exact phase shifts, order kept across shape changes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_planner.motion.formation import arc_positions, sample_formation
from wow_planner.motion.shapes import ShapeError, build_path
from wow_proto.clips import (
    ArcShape,
    CircleShape,
    EllipseShape,
    FigureEightShape,
    GridShape,
    HeartShape,
    LineShape,
    MotionParams,
    PolygonShape,
    SpiralShape,
    StarShape,
    SvgShape,
)
from wow_proto.curves import Curve, Keyframe

SHAPES = [
    CircleShape(),
    EllipseShape(minor_ratio=0.4),
    LineShape(),
    ArcShape(sweep_rad=2.0),
    PolygonShape(sides=5),
    StarShape(points=6, inner_ratio=0.4),
    GridShape(rows=3, cols=4),
    SpiralShape(turns=2.5),
    HeartShape(),
    FigureEightShape(),
    SvgShape(path_d="M 0 0 C 30 -40 70 -40 100 0 S 170 40 200 0"),
]
CLOSED = [CircleShape(), EllipseShape(), PolygonShape(sides=7), StarShape(), HeartShape(), FigureEightShape()]


@settings(max_examples=40, deadline=None)
@given(
    shape=st.sampled_from(SHAPES),
    n=st.integers(min_value=1, max_value=80),
    scale=st.floats(min_value=1.0, max_value=200.0),
    aspect=st.floats(min_value=0.2, max_value=3.0),
    cx=st.floats(min_value=-100, max_value=100),
    phase=st.floats(min_value=-2.0, max_value=2.0),
)
def test_exactly_n_points_inside_the_bbox(
    shape: object, n: int, scale: float, aspect: float, cx: float, phase: float
) -> None:
    params = MotionParams(shape=shape, x_m=cx, y_m=-cx / 2, scale_m=scale, aspect=aspect, phase=phase)
    f = sample_formation(params, n, [0.0])
    assert f.pos_m.shape == (n, 1, 2)
    half_w, half_h = scale / 2 + 1e-6, scale * aspect / 2 + 1e-6
    assert np.all(np.abs(f.pos_m[:, 0, 0] - cx) <= half_w)
    assert np.all(np.abs(f.pos_m[:, 0, 1] + cx / 2) <= half_h)


@settings(max_examples=40, deadline=None)
@given(
    shape=st.sampled_from(CLOSED),
    n=st.integers(min_value=2, max_value=60),
    phase=st.floats(min_value=0.0, max_value=1.0),
)
def test_phase_shift_is_exact_in_arc_length(shape: object, n: int, phase: float) -> None:
    path = build_path(shape)  # type: ignore[arg-type]
    total = float(path.cumulative[-1])
    base = arc_positions(path, n, np.array([0.0]))[0]
    moved = arc_positions(path, n, np.array([phase]))[0]
    shift = np.mod(moved - base, total)
    expected = math.fmod(phase * total, total)
    assert np.allclose(np.minimum(shift, total - shift), min(expected, total - expected), atol=1e-9)


def test_closed_paths_spread_evenly_and_open_paths_include_endpoints() -> None:
    circle = sample_formation(MotionParams(shape=CircleShape(), scale_m=20.0), 12, [0.0]).pos_m[:, 0]
    gaps = np.hypot(*np.diff(np.vstack([circle, circle[:1]]), axis=0).T)
    assert np.allclose(gaps, gaps[0], rtol=1e-3)
    line = sample_formation(MotionParams(shape=LineShape(), scale_m=10.0), 5, [0.0]).pos_m[:, 0]
    assert np.allclose(line[:, 0], [-5, -2.5, 0, 2.5, 5])


def test_changing_the_shape_keeps_the_order_along_the_path() -> None:
    n = 16
    a = sample_formation(MotionParams(shape=CircleShape(), scale_m=20), n, [0.0]).pos_m[:, 0]
    b = sample_formation(MotionParams(shape=PolygonShape(sides=4), scale_m=20), n, [0.0]).pos_m[:, 0]
    for formation in (a, b):
        angle = np.unwrap(np.arctan2(formation[:, 1], formation[:, 0]))
        assert np.all(np.diff(angle) > 0)
    # Each vessel lands near where it was: no vessel jumps across the formation.
    assert np.max(np.hypot(*(a - b).T)) < 20 * 0.3


def test_formations_move_with_curves() -> None:
    spin = Curve(keyframes=[Keyframe(t_s=0, value=0.0), Keyframe(t_s=10, value=math.pi)])
    breathe = Curve(
        keyframes=[Keyframe(t_s=0, value=10.0), Keyframe(t_s=10, value=20.0, easing="smoothstep")]
    )
    params = MotionParams(shape=CircleShape(), scale_m=10, curves={"rotation_rad": spin, "scale_m": breathe})
    f = sample_formation(params, 8, [0.0, 10.0])
    r0 = np.hypot(*f.pos_m[:, 0].T)
    r1 = np.hypot(*f.pos_m[:, 1].T)
    assert np.allclose(r0, 5.0, atol=1e-3)
    assert np.allclose(r1, 10.0, atol=1e-3)
    assert np.allclose(f.pos_m[0, 1] / 10.0, -f.pos_m[0, 0] / 5.0, atol=1e-3)


@pytest.mark.parametrize("d", ["", "M 0 0", "not a path at all"])
def test_bad_svg_is_a_clear_error(d: str) -> None:
    with pytest.raises((ShapeError, ValueError)):
        build_path(SvgShape.model_construct(kind="svg", path_d=d))


def test_tangent_heading_follows_the_circle() -> None:
    params = MotionParams(shape=CircleShape(), scale_m=10, heading_mode="tangent")
    f = sample_formation(params, 6, [0.0])
    radial = np.arctan2(f.pos_m[:, 0, 1], f.pos_m[:, 0, 0])
    assert np.allclose(np.cos(f.heading_rad[:, 0] - radial), 0.0, atol=0.02)
