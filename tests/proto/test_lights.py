"""wow_proto.lights: intensity applied as the exact rounded product; a track's runs of one colour."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_proto.lights import colour_runs, lit_rgb


def test_every_colour_and_intensity_byte_rounds_like_the_exact_quotient() -> None:
    colour, level = np.meshgrid(np.arange(256), np.arange(256), indexing="ij")
    rgbi = np.stack([colour, colour, 255 - colour, level], axis=-1).astype(np.uint8)
    exact = np.floor(rgbi[..., :3].astype(np.float64) * level[..., None] / 255.0 + 0.5)
    lit = lit_rgb(rgbi)
    assert lit.dtype == np.uint8 and lit.shape == (256, 256, 3)
    assert np.array_equal(lit, exact.astype(np.uint8))
    assert np.array_equal(lit_rgb(rgbi[:, :, None]), lit[:, :, None])  # any leading shape


@settings(max_examples=100, deadline=None)
@given(st.lists(st.sampled_from([(0, 0, 0), (255, 0, 0), (255, 0, 1), (9, 9, 9)]), min_size=1, max_size=60))
def test_colour_runs_partition_the_track_into_runs_of_one_colour(colours: list[tuple[int, int, int]]) -> None:
    rgb = np.array(colours, dtype=np.uint8)
    starts, ends = colour_runs(rgb)
    assert starts[0] == 0 and ends[-1] == len(rgb) and np.array_equal(starts[1:], ends[:-1])
    for a, b in zip(starts, ends, strict=True):
        assert b > a and (rgb[a:b] == rgb[a]).all()
    assert all((rgb[s] != rgb[s - 1]).any() for s in starts[1:])  # runs are maximal
