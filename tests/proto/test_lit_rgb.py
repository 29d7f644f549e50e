"""lit_rgb: a zone's colour with its intensity applied, exactly the rounded product, for every byte pair."""

from __future__ import annotations

import numpy as np
from wow_proto.show_sampler import lit_rgb


def test_every_colour_and_intensity_byte_rounds_like_the_exact_quotient() -> None:
    colour, level = np.meshgrid(np.arange(256), np.arange(256), indexing="ij")
    rgbi = np.stack([colour, colour, 255 - colour, level], axis=-1).astype(np.uint8)
    exact = np.floor(rgbi[..., :3].astype(np.float64) * level[..., None] / 255.0 + 0.5)
    lit = lit_rgb(rgbi)
    assert lit.dtype == np.uint8 and lit.shape == (256, 256, 3)
    assert np.array_equal(lit, exact.astype(np.uint8))
    assert np.array_equal(lit_rgb(rgbi[:, :, None]), lit[:, :, None])  # any leading shape
