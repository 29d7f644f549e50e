"""Packed previews as patches: applying the runs to the base gives the new window, byte for byte."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError
from wow_planner.preview import Packed, PreviewCache, changed_runs
from wow_proto.planner import SampleRun


def packed(motion: np.ndarray, rgb: np.ndarray, rate_hz: float = 10.0) -> Packed:
    ids = tuple(f"vessel-{j + 1:02d}" for j in range(motion.shape[1]))
    return Packed(0.0, rate_hz, ids, motion.astype("<f4"), rgb.astype("<u1"))


def apply(base: Packed, runs: list[SampleRun], new: Packed) -> tuple[np.ndarray, np.ndarray]:
    """What the Studio does with a patch: the base, with the runs' rows taken from the patch arrays."""
    motion, rgb = base.motion.copy(), base.rgb.copy()
    rows = [np.arange(r.first, r.first + r.count) for r in runs]
    if rows:
        sel = np.concatenate(rows)
        motion[sel], rgb[sel] = new.motion[sel], new.rgb[sel]
    return motion, rgb


@st.composite
def edited(draw: st.DrawFn) -> tuple[Packed, Packed]:
    n_t, n_v = draw(st.integers(1, 120)), draw(st.integers(1, 5))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    motion = rng.normal(size=(n_t, n_v, 4))
    rgb = rng.integers(0, 256, size=(n_t, n_v, 9))
    new_m, new_rgb = motion.copy(), rgb.copy()
    for _ in range(draw(st.integers(0, 4))):
        a = draw(st.integers(0, n_t - 1))
        b = draw(st.integers(a, n_t - 1))
        if draw(st.booleans()):
            new_m[a : b + 1, draw(st.integers(0, n_v - 1)), draw(st.integers(0, 3))] += 0.5
        else:
            new_rgb[a : b + 1, draw(st.integers(0, n_v - 1)), draw(st.integers(0, 8))] ^= 1
    return packed(motion, rgb), packed(new_m, new_rgb)


@settings(max_examples=200, deadline=None)
@given(edited(), st.integers(0, 20))
def test_a_patch_applied_to_its_base_is_the_new_window(pair: tuple[Packed, Packed], gap: int) -> None:
    old, new = pair
    runs = changed_runs(old, new, gap)
    motion, rgb = apply(old, runs, new)
    assert np.array_equal(motion, new.motion) and np.array_equal(rgb, new.rgb)
    ends = [r.first + r.count for r in runs]
    assert all(b.first - e > gap for e, b in zip(ends, runs[1:], strict=False))  # merged when closer


def test_an_unchanged_window_is_an_empty_patch_and_one_changed_sample_is_one_run() -> None:
    base = packed(np.zeros((50, 3, 4)), np.zeros((50, 3, 9)))
    assert changed_runs(base, base) == []
    motion = base.motion.copy()
    motion[17, 2, 1] = 1.0
    assert changed_runs(base, packed(motion, base.rgb)) == [SampleRun(first=17, count=1)]


def test_the_cache_keeps_the_recent_bases_within_its_bytes() -> None:
    one = packed(np.zeros((100, 2, 4)), np.zeros((100, 2, 9)))  # 4,200 bytes
    cache = PreviewCache(max_bytes=3 * one.nbytes)
    ids = [cache.put(one) for _ in range(5)]
    assert len(cache) == 3 and cache.get(ids[0]) is None and cache.get(None) is None
    hit = cache.get(ids[-1])
    assert hit is not None and hit[1] is one


def test_a_patch_model_rejects_runs_that_overlap_or_leave_the_window() -> None:
    from wow_proto.examples import all_examples
    from wow_proto.planner import PreviewPacked

    good = all_examples()["PreviewPacked"].model_dump()
    for runs in ([{"first": 49, "count": 2}], [{"first": 3, "count": 1}, {"first": 3, "count": 1}]):
        bad = good | {"runs": runs}
        with pytest.raises(ValidationError):
            PreviewPacked.model_validate(bad)
    with pytest.raises(ValidationError, match="full preview"):
        PreviewPacked.model_validate(good | {"base_preview_id": None})
