"""The bar decoder: evidence decides the bar, and the preferred bar length only breaks near-ties."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from wow_audio.rhythm.meter import BAR_CENTRE_S, METERS, bar_length_prior, decode_meter


def _accents(n_beats: int, every: int, strong: float, middle: float) -> np.ndarray:
    """Evidence with a strong accent every `every` beats and a weaker one half-way between [z units]."""
    ev = np.full(n_beats, -0.5)
    ev[::every] = strong
    ev[every // 2 :: every] = middle
    return ev


def test_an_ambiguous_half_bar_accent_is_grouped_by_the_bar_length() -> None:
    # A strong accent on beat 1 and a slight one on beat 3 read as bars of 2 or of 4; the beat period
    # settles which.
    ev = _accents(64, 4, 1.5, 0.25)
    fast = decode_meter(ev, np.full(64, 0.25))  # 240 BPM: 2 beats are a 0.5 s bar, 4 beats a 1 s bar
    slow = decode_meter(ev, np.full(64, 1.0))  # 60 BPM: 2 beats are a 2 s bar, 4 beats a 4 s bar
    assert int(np.median(fast.beats_per_bar)) == 4
    assert int(np.median(slow.beats_per_bar)) == 2
    assert list(np.flatnonzero(fast.positions == 1)[:3]) == [0, 4, 8]


def test_clear_evidence_outweighs_the_preferred_bar_length() -> None:
    # Every other beat accented and nothing in between: bars of 2, even at 0.6 s a bar.
    ev = _accents(64, 2, 2.0, 2.0)
    ev[1::2] = -1.5
    track = decode_meter(ev, np.full(64, 0.3))
    assert int(np.median(track.beats_per_bar)) == 2
    # Three-beat bars stay three at a slow beat, where six beats would be nearer the preferred length.
    ev3 = np.tile([2.0, -1.0, -1.0], 24)
    assert int(np.median(decode_meter(ev3, np.full(72, 0.8)).beats_per_bar)) == 3


def test_without_beat_periods_the_decoder_uses_the_evidence_alone() -> None:
    ev = np.tile([2.0, -1.0, -1.0, -1.0, -1.0], 12)
    track = decode_meter(ev)
    assert int(np.median(track.beats_per_bar)) == 5
    assert np.all((track.confidence >= 0) & (track.confidence <= 1))


@given(st.floats(min_value=0.15, max_value=2.0))
def test_the_preference_peaks_at_the_bar_nearest_the_centre(period_s: float) -> None:
    prior = bar_length_prior(np.array([period_s]))
    best = max(METERS, key=lambda m: float(prior[m][0]))
    nearest = min(METERS, key=lambda m: abs(np.log2(m * period_s / BAR_CENTRE_S)))
    assert best == nearest
    assert all(float(prior[m][0]) <= 0.0 for m in METERS)
