"""The spatial hash against every pair: the same close pairs, whatever the crowding."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_proto import spatial


def _truth(pos_m: np.ndarray, radius_m: float) -> set[tuple[int, int, int]]:
    d = pos_m[:, None] - pos_m[None, :]
    dist = np.hypot(d[..., 0], d[..., 1])
    return {(a, b, c) for a, b, c in zip(*np.nonzero(dist <= radius_m), strict=True) if a < b}


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(spatial.DENSE_LIMIT + 1, 160),
    k=st.integers(1, 4),
    extent_m=st.floats(0.5, 60.0),
    radius_m=st.floats(0.2, 5.0),
    seed=st.integers(0, 2**31),
)
def test_hashed_pairs_are_exactly_the_close_pairs(
    n: int, k: int, extent_m: float, radius_m: float, seed: int
) -> None:
    # A small extent piles many vessels into one cell, a large one leaves most cells with one or none.
    pos = np.random.default_rng(seed).uniform(-extent_m, extent_m, size=(n, k, 2))
    i, j, kk = spatial.candidate_pairs(pos, radius_m)
    found = list(zip(i.tolist(), j.tolist(), kk.tolist(), strict=True))
    assert len(found) == len(set(found))  # each pair once
    assert set(found) == _truth(pos, radius_m)
