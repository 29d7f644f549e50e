"""The show area's depth grid against the exact polygon test: same answer wherever it matters."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_planner.motion.area import area_field, inside_depth_m


def star_polygon(seed: int, vertices: int) -> np.ndarray:
    """A simple (non-self-intersecting), usually non-convex polygon: a star of random radii."""
    rng = np.random.default_rng(seed)
    angle = np.sort(rng.uniform(0, 2 * np.pi, vertices))
    radius = rng.uniform(10, 80, vertices)
    return np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=1) + rng.uniform(-500, 500, 2)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31), st.integers(3, 12), st.floats(-5.0, 20.0))
def test_the_grid_bound_is_exact_below_the_level_and_a_lower_bound_above(
    seed: int, vertices: int, level_m: float
) -> None:
    polygon = star_polygon(seed, vertices)
    rng = np.random.default_rng(seed + 1)
    points = polygon.mean(axis=0) + rng.uniform(-100, 100, size=(40, 50, 2))
    exact = inside_depth_m(points, polygon)
    got = area_field(polygon).depth_below(points, level_m)
    below = exact < level_m
    np.testing.assert_allclose(got[below], exact[below], atol=1e-9)
    assert np.all(got[~below] <= exact[~below] + 1e-9) and np.all(got[~below] >= level_m)


def test_the_grid_is_built_once_per_area() -> None:
    square = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    assert area_field(square) is area_field(square.copy())
    assert area_field(square).depth_below(np.array([[5.0, 5.0]]), 1.0)[0] >= 1.0
