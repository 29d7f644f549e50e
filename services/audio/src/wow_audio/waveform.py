"""A min/max peaks pyramid of the mono signal, so the browser never decodes audio."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

F32 = npt.NDArray[np.float32]
BASE_BUCKET = 256
"""Samples per bucket at the finest level [1]; each coarser level doubles it."""
MIN_BUCKETS = 64


def pyramid(mono: F32) -> list[tuple[F32, F32]]:
    """[(min, max)] per level, finest first; level l has buckets of BASE_BUCKET·2^l samples."""
    n = len(mono)
    pad = (-n) % BASE_BUCKET
    padded = np.pad(mono, (0, pad), mode="edge") if n else np.zeros(BASE_BUCKET, np.float32)
    frames = padded.reshape(-1, BASE_BUCKET)
    lo, hi = frames.min(axis=1), frames.max(axis=1)
    levels = [(lo.astype(np.float32), hi.astype(np.float32))]
    while len(lo) >= 2 * MIN_BUCKETS:
        if len(lo) % 2:
            lo, hi = np.append(lo, lo[-1]), np.append(hi, hi[-1])
        lo, hi = lo.reshape(-1, 2).min(axis=1), hi.reshape(-1, 2).max(axis=1)
        levels.append((lo.astype(np.float32), hi.astype(np.float32)))
    return levels
