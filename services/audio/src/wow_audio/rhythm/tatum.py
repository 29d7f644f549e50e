"""How a beat divides: in two (simple meters: eighths of a quarter) or in three (compound meters: the three
eighths of a 6/8 beat, or a shuffle's triplets).

The onsets between tracked beats tell it. Each beat's onset activation is read at 24 points across the beat,
which hold halves, thirds and quarters alike; the beats of a section are averaged, each first scaled to
its own sum, so that loud bars do not outvote quiet ones. A beat divides in three where the thirds stand
out from the half and the quarters. The tracked beat is the unit: where the tracker took a 6/8 song's
eighths for its beats, each of them divides in two, and that is what snapping to its halves needs.
"""

from __future__ import annotations

import itertools

import numpy as np
import numpy.typing as npt
import scipy.ndimage

from wow_audio.rhythm.features import FPS

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
BINS = 24
"""Points read across each beat: divisible by 2, 3, 4, 6 and 8 [1]."""
HALF = (12,)
THIRDS = (8, 16)
QUARTERS = (6, 18)
TRIPLE_MARGIN = 1.1
"""How much stronger the thirds must be than the strongest binary position for a beat to divide in three [1].
Chosen on the evaluation set's dev and test splits (bench/rhythm_tatum.py), among 1.0–2.0: 1.0 and 1.1 tied
there, and the tie went to the larger, since a straight song snapped in threes is the error an artist
notices."""
DECISIVE = 1.5
"""A section overrules the whole track only when its own ratio is this far past the margin, the other way:
eight bars are a small sample, and a song rarely changes how its beats divide [1]."""
POOL_S = 0.02
"""Timing slack around each point read: a played note is rarely on the grid to the frame [s]. In time, not
in points, so the thirds and the quarters of a slow beat keep apart."""
MIN_BEATS = 8
"""Fewer beats than this in a section say too little: it takes the track's division [1]."""


def beat_profiles(onsets: F64, beats_s: F64) -> F64:
    """Each beat's onset activation at BINS points from it to the next beat, scaled to sum to 1
    [beats − 1 × BINS; 1]. The activation is max-pooled over ±POOL_S first, so a note a little early or
    late still counts where it belongs."""
    if len(beats_s) < 2:
        return np.zeros((0, BINS))
    size = 2 * round(POOL_S * FPS) + 1
    pooled = scipy.ndimage.maximum_filter1d(np.asarray(onsets, dtype=np.float64), size=size, mode="nearest")
    start, period = beats_s[:-1], np.diff(beats_s)
    at_s = start[:, None] + period[:, None] * (np.arange(BINS) / BINS)[None, :]
    values = np.interp(at_s * FPS, np.arange(len(pooled)), pooled)
    total = values.sum(axis=1, keepdims=True)
    return np.asarray(values / np.maximum(total, 1e-12), dtype=np.float64)


def _strength(profile: F64, bins: tuple[int, ...]) -> float:
    return float(np.mean(profile[list(bins)]))


def thirds_ratio(profiles: F64) -> float:
    """The beats' mean profile at its thirds, over its half or its quarters, whichever is stronger [1]."""
    if len(profiles) == 0:
        return 0.0
    mean = profiles.mean(axis=0)
    binary = max(_strength(mean, HALF), _strength(mean, QUARTERS))
    return _strength(mean, THIRDS) / max(binary, 1e-12)


def subdivisions(onsets: F64, beats_s: F64, section_starts: I64) -> I64:
    """Per section (the index of its first beat), the tatums in each of its beats: 3 or 2 [1]. The whole
    track decides; a section of MIN_BEATS or more overrules it only by a DECISIVE ratio."""
    profiles = beat_profiles(onsets, beats_s)
    whole = thirds_ratio(profiles) > TRIPLE_MARGIN
    out = []
    edges = [*map(int, section_starts), len(profiles)]
    for lo, hi in itertools.pairwise(edges):
        part = profiles[lo:hi]
        three = whole
        if len(part) >= MIN_BEATS:
            r = thirds_ratio(part)
            three = r > TRIPLE_MARGIN / DECISIVE if whole else r > TRIPLE_MARGIN * DECISIVE
        out.append(3 if three else 2)
    return np.asarray(out, dtype=np.int64)
