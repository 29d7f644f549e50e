"""The bar decoder: evidence decides the bar, and the preferred bar length only breaks near-ties."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from wow_audio.rhythm.meter import (
    BAR_CENTRE_S,
    CHANGE_COST,
    METER_PRIOR,
    METERS,
    MeterTrack,
    alternation,
    bar_contrast,
    bar_length_prior,
    decode_meter,
    every_other,
    fixed_bars,
    merge_bars,
    split_bars,
)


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


def _bars(n_beats: int, m: int) -> MeterTrack:
    positions = (np.arange(n_beats) % m + 1).astype(np.int64)
    return MeterTrack(positions, np.full(n_beats, m, dtype=np.int64), np.ones(n_beats))


@pytest.mark.parametrize(
    ("m", "period_s", "weak", "split"),
    [
        (4, 0.3, 0.2, 4),  # 200 BPM, bars of 4 alternating: half-bars of a kit's eighths
        (4, 0.3, 0.8, 0),  # the same bars, all as strong: bars
        (4, 0.3, 0.45, 4),  # a contrast of 0.33: a kit's half-bars too
        (4, 0.3, 0.6, 0),  # 0.2: as much as bars of a band at its beat alternate
        (4, 0.42, 0.2, 0),  # 143 BPM: halved to 71, slower than a kit's eighths are tracked
        (3, 0.3, 0.2, 0),  # bars of 3 alternating could be bars of 6: the notation's call
        (2, 0.3, 0.2, 0),
    ],
)
def test_half_bars_are_split_only_where_a_double_bar_could_not_be_counted(
    m: int, period_s: float, weak: float, split: int
) -> None:
    beats = np.arange(64, dtype=np.float64) * period_s
    track = _bars(64, m)
    strength = np.full(64, 0.05)
    down = np.flatnonzero(track.positions == 1)
    strength[down[0::2]], strength[down[1::2]] = 0.9, weak
    assert split_bars(beats, track, strength) == split


def test_a_meter_that_changes_is_not_split() -> None:
    track = _bars(64, 4)
    lengths = np.r_[np.full(32, 4), np.full(32, 5)].astype(np.int64)
    mixed = MeterTrack(track.positions, lengths, track.confidence)
    strength = np.where(np.arange(64) % 8 == 0, 0.9, 0.05)
    assert split_bars(np.arange(64, dtype=np.float64) * 0.3, track, strength) == 4
    assert split_bars(np.arange(64, dtype=np.float64) * 0.3, mixed, strength) == 0


@given(st.lists(st.floats(min_value=0.0, max_value=1.0), min_size=4, max_size=40))
def test_bar_contrast_is_a_share_blind_to_which_set_is_strong(strength: list[float]) -> None:
    x = np.asarray(strength)
    c = bar_contrast(x)
    assert 0.0 <= c <= 1.0
    # Which of the two sets is the strong one does not matter: reversed, an even count swaps them.
    even = x[: len(x) // 2 * 2]
    assert bar_contrast(even[::-1]) == pytest.approx(bar_contrast(even), abs=1e-9)
    assert bar_contrast(np.full(len(x), float(x[0]))) == pytest.approx(0.0, abs=1e-12)


def test_every_other_keeps_the_stronger_phase_and_fixed_bars_start_on_the_evidence() -> None:
    strength = np.tile([0.6, 0.9], 10)
    keep = every_other(strength)
    assert keep.sum() == 10 and np.all(np.flatnonzero(keep) % 2 == 1)
    evidence = np.tile([-1.0, 2.0, -1.0, 0.0], 6)  # bars of 4 that start on the second beat
    bars = fixed_bars(evidence, 4)
    assert list(np.flatnonzero(bars.positions == 1)[:3]) == [1, 5, 9]
    assert bars.positions[0] == 4 and np.all(bars.beats_per_bar == 4)
    assert np.all((bars.confidence >= 0) & (bars.confidence <= 1))


def _alternating_twos(
    n_beats: int, strong: float, weak: float, seed: int = 0
) -> tuple[np.ndarray, MeterTrack]:
    """Decoded bars of 2 from beat 1 whose downbeats alternate `strong`, `weak` (a 4/4 with a kick on 1
    and 3), with a little noise on every beat [z units]."""
    ev = np.random.default_rng(seed).normal(0.0, 0.3, n_beats) - 0.8
    down = np.arange(1, n_beats, 2)
    ev[down[0::2]] += strong + 0.8
    ev[down[1::2]] += weak + 0.8
    positions = ((np.arange(n_beats) - 1) % 2 + 1).astype(np.int64)
    return ev, MeterTrack(positions, np.full(n_beats, 2, dtype=np.int64), np.ones(n_beats))


def test_bars_of_2_that_alternate_become_bars_of_4_from_the_stronger_downbeats() -> None:
    ev, track = _alternating_twos(64, 1.5, 0.2)
    merged = merge_bars(ev, track)
    assert merged is not None and np.all(merged.beats_per_bar == 4)
    assert list(np.flatnonzero(merged.positions == 1)[:3]) == [1, 5, 9]
    assert merged.positions[0] == 4
    # The stronger downbeats are the odd ones: the bars start on them.
    ev, track = _alternating_twos(64, 0.2, 1.5)
    merged = merge_bars(ev, track)
    assert merged is not None and list(np.flatnonzero(merged.positions == 1)[:2]) == [3, 7]


@pytest.mark.parametrize(
    ("n_beats", "strong", "weak"),
    [
        (64, 1.0, 1.0),  # every bar as strong: a 2/4
        (64, 0.9, 0.5),  # a steady small difference (a chord louder every other bar) is no bar line lost
        (14, 3.0, 0.0),  # 7 downbeats: too few to tell
    ],
)
def test_bars_of_2_stay_unless_they_alternate_clearly(n_beats: int, strong: float, weak: float) -> None:
    ev, track = _alternating_twos(n_beats, strong, weak)
    assert merge_bars(ev, track) is None


def test_only_bars_of_2_throughout_are_merged() -> None:
    ev = np.tile([2.0, -1.0, 0.2], 30)  # bars of 3 whose downbeats do not alternate at all
    threes = MeterTrack((np.arange(90) % 3 + 1).astype(np.int64), np.full(90, 3, dtype=np.int64), np.ones(90))
    assert merge_bars(ev, threes) is None
    ev, track = _alternating_twos(64, 1.5, 0.2)
    mixed = MeterTrack(
        track.positions, np.r_[np.full(60, 2), np.full(4, 4)].astype(np.int64), track.confidence
    )
    assert merge_bars(ev, mixed) is None
    assert (
        merge_bars(np.zeros(0), MeterTrack(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0))) is None
    )


@given(st.lists(st.floats(min_value=-3.0, max_value=3.0), min_size=8, max_size=40), st.floats(-2.0, 2.0))
def test_alternation_swaps_sign_with_the_sets_and_ignores_a_shift(values: list[float], shift: float) -> None:
    x = np.asarray(values)
    gap, t = alternation(x)
    gap_shifted, t_shifted = alternation(x + shift)
    assert gap_shifted == pytest.approx(gap, abs=1e-9) and t_shifted == pytest.approx(t, rel=1e-6, abs=1e-6)
    even = x[: len(x) // 2 * 2]
    swapped = np.empty_like(even)
    swapped[0::2], swapped[1::2] = even[1::2], even[0::2]
    assert alternation(swapped)[0] == pytest.approx(-alternation(even)[0], abs=1e-9)
    assert np.sign(gap) == np.sign(t) or gap == 0.0


def _path_score(
    states: list[tuple[int, int]], evidence: np.ndarray, bar_prior: dict[int, np.ndarray]
) -> float:
    """The decoder's model, written out: a meter prior at the start, the evidence on every downbeat, and at
    each bar line the change cost, an eighth of the meter prior and the bar-length prior."""
    total = sum(METER_PRIOR.values())
    m0, k0 = states[0]
    score = float(np.log(METER_PRIOR[m0] / total)) + (float(evidence[0]) if k0 == 0 else 0.0)
    for t in range(1, len(states)):
        (m_prev, _), (m, k) = states[t - 1], states[t]
        if k == 0:
            score += -(CHANGE_COST if m != m_prev else 0.0) + float(np.log(METER_PRIOR[m] / total)) / 8
            score += float(bar_prior[m][t]) + float(evidence[t])
    return score


def _every_path(n: int) -> list[list[tuple[int, int]]]:
    paths = [[(m, k)] for m in METERS for k in range(m)]
    for _ in range(n - 1):
        paths = [
            [*p, nxt]
            for p in paths
            for nxt in ([(p[-1][0], p[-1][1] + 1)] if p[-1][1] + 1 < p[-1][0] else [(m, 0) for m in METERS])
        ]
    return paths


@given(
    st.lists(st.floats(min_value=-3.0, max_value=3.0), min_size=1, max_size=6),
    st.floats(min_value=0.2, max_value=1.2),
)
def test_the_decoded_bars_are_the_best_scoring_bar_structure(values: list[float], period_s: float) -> None:
    evidence = np.asarray(values)
    periods = np.full(len(evidence), period_s)
    track = decode_meter(evidence, periods)
    decoded = [(int(m), int(k) - 1) for m, k in zip(track.beats_per_bar, track.positions, strict=True)]
    paths = _every_path(len(evidence))
    assert decoded in paths
    prior = bar_length_prior(periods)
    best = max(_path_score(p, evidence, prior) for p in paths)
    assert _path_score(decoded, evidence, prior) == pytest.approx(best, abs=1e-9)
