"""Show.poses_many, the fleet monitor's one-pass sampler, agrees with motion_at sample for sample."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_proto.show_sampler import Show
from wow_vessel.sim import testshow

SHOW = Show.from_bytes(testshow.build(5))


@settings(max_examples=50, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, 4), st.floats(-5.0, SHOW.header.duration_s + 5.0, allow_nan=False)),
        min_size=1,
        max_size=40,
    )
)
def test_poses_many_is_motion_at_for_every_sample(samples: list[tuple[int, float]]) -> None:
    ids = [SHOW.vessel_ids[i] for i, _ in samples]
    times = [t for _, t in samples]
    x, y, psi = SHOW.poses_many(ids, times)
    for k, (vid, t) in enumerate(zip(ids, times, strict=True)):
        m = SHOW.motion_at(vid, [t])
        assert np.allclose([x[k], y[k], psi[k]], [m["x_m"][0], m["y_m"][0], m["heading_rad"][0]], atol=1e-9)
