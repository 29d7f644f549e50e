"""The rhythm evaluation's truth: the beat grid of a score as the rendered audio plays it."""

from __future__ import annotations

import music21 as m21
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.rhythm_set import (
    TempoCurve,
    TempoMark,
    beats_in_range,
    mark_in_force,
    marked_beat_bpm,
    score_grid,
    tempo_word_bpm,
)


def _tune(bars_q: list[float], pickup_q: float = 0.0, pad_pickup: bool = True) -> m21.stream.Score:
    """A 2/4 melody in eighths: an optional pickup, then measures of the given lengths [quarters], laid
    end to end the way music21's ABC parser lays out a tune (a short measure is not padded)."""
    part = m21.stream.Part()  # type: ignore[no-untyped-call]
    offset = 0.0
    lengths = ([pickup_q] if pickup_q else []) + bars_q
    for i, length in enumerate(lengths):
        m = m21.stream.Measure(number=i)
        if i == 0:
            m.insert(0, m21.meter.TimeSignature("2/4"))
        if i == 0 and pickup_q and pad_pickup:
            m.paddingLeft = 2.0 - pickup_q
        for k in range(round(length / 0.5)):
            m.insert(k * 0.5, m21.note.Note(60 + k % 5, quarterLength=0.5))
        part.insert(offset, m)
        offset += length
    score = m21.stream.Score()
    score.insert(0, part)
    return score


def test_a_bar_split_at_a_repeat_is_one_bar_and_its_beats_run_on() -> None:
    """Brightest Eyes' layout: a half-beat pickup, eight bars, a bar split 1.5 + 0.5 at the repeat."""
    grid = score_grid(_tune([2.0] * 7 + [1.5, 0.5] + [2.0] * 8, pickup_q=0.5))
    assert np.allclose(np.diff(grid.beats_q), 1.0)
    assert 16.0 not in grid.downs_q  # the split bar's second part
    assert np.allclose(np.diff(grid.downs_q), 2.0)
    assert grid.beats_q[0] == 0.5  # the pickup is an upbeat eighth: no beat in it


@pytest.mark.parametrize("pad_pickup", [True, False])
def test_a_pickup_has_beats_and_no_downbeat(pad_pickup: bool) -> None:
    grid = score_grid(_tune([2.0] * 4, pickup_q=1.0, pad_pickup=pad_pickup))
    assert grid.downs_q[0] == 1.0
    assert grid.beats_q[0] == 0.0


@settings(max_examples=25, deadline=None)
@given(
    pickup_q=st.sampled_from([0.0, 0.5, 1.0, 1.5]),
    bars=st.integers(2, 10),
    completes=st.booleans(),
)
def test_a_looped_score_keeps_its_beats_even(pickup_q: float, bars: int, completes: bool) -> None:
    """Played again and again, the score's bars run on: whether its last bar is whole or is completed by
    the pickup, the looped beats are evenly spaced and the downbeats a bar apart."""
    last = 2.0 - pickup_q if completes and pickup_q else 2.0
    grid = score_grid(_tune([2.0] * bars + [last], pickup_q=pickup_q))
    beats = np.array(grid.looped(grid.beats_q, 4))
    downs, counts = grid.looped_bars(4)
    assert np.allclose(np.diff(beats), 1.0)
    assert np.allclose(np.diff(downs), 2.0)
    assert set(counts) == {2}


@pytest.mark.parametrize("pickup_q", [0.0, 0.5, 1.0])
def test_the_band_plays_on_the_beats_the_truth_counts(pickup_q: float) -> None:
    """Through a split bar and after a pickup, the band's bass marks each downbeat and nothing else, and
    its chords and drums fall on the truth's beats."""
    import random

    from bench.rhythm_set import band_arrangement

    score = _tune([2.0] * 5 + [1.5, 0.5] + [2.0] * 3 + [0.5, 1.5] + [2.0] * 2, pickup_q=pickup_q)
    grid = score_grid(score)
    parts = {name: part for name, part, _program in band_arrangement(score, random.Random(1), drums=True)}
    bass = sorted(float(n.offset) for n in parts["bass"].flatten().notes)
    chords = {float(n.offset) for n in parts["chords"].flatten().notes}
    kit = {float(n.offset) for n in parts["drums"].flatten().notes}
    assert bass == pytest.approx(grid.downs_q)
    assert chords | set(bass) == kit
    assert kit <= {round(b, 6) for b in grid.beats_q}
    assert not chords & set(bass)


@pytest.mark.parametrize(
    ("text", "bpm"),
    [
        ("Allegro molto.", 144.0),
        ("Allegro moderato", 128.0),
        ("Adagio ma non troppo", 56.0),
        ("Nicht schnell", 76.0),
        ("Presto", 184.0),
        ("cresc.", None),
        ("Trio.", None),
        ("Allegretto", 108.0),
    ],
)
def test_a_tempo_word_reads_as_its_longest_known_phrase(text: str, bpm: float | None) -> None:
    assert tempo_word_bpm(text) == bpm


def _marked(ts: str, mark: m21.base.Music21Object | None, at_bar: int = 0) -> m21.stream.Score:
    score = _tune([2.0] * 6)
    measures = list(score.parts[0].getElementsByClass(m21.stream.Measure))
    first = measures[0].getElementsByClass(m21.meter.TimeSignature).first()
    assert first is not None
    measures[0].replace(first, m21.meter.TimeSignature(ts))
    if mark is not None:
        measures[at_bar].insert(0, mark)
    return score


def test_a_metronome_mark_in_the_opening_counts_at_the_beat() -> None:
    half_is_60 = m21.tempo.MetronomeMark(number=60, referent=m21.duration.Duration(2.0))
    assert marked_beat_bpm(_marked("2/4", half_is_60), beat_q=1.0) == pytest.approx(120.0)


def test_a_tempo_word_on_a_long_beat_is_counted_slower() -> None:
    allegro = m21.expressions.TextExpression("Allegro")  # type: ignore[no-untyped-call]
    assert marked_beat_bpm(_marked("2/4", allegro), beat_q=1.0) == pytest.approx(132.0)
    assert marked_beat_bpm(_marked("6/8", allegro), beat_q=1.5) == pytest.approx(88.0)


def test_a_score_without_a_mark_in_its_opening_has_no_marked_tempo() -> None:
    assert marked_beat_bpm(_marked("2/4", None), beat_q=1.0) is None
    late = m21.expressions.TextExpression("Presto")  # type: ignore[no-untyped-call]
    assert marked_beat_bpm(_marked("2/4", late, at_bar=4), beat_q=1.0) is None


def test_the_mark_in_force_is_the_last_one_before_the_excerpt_starts() -> None:
    marks = [TempoMark(0.0, 132.0, False), TempoMark(40.0, 56.0, False), TempoMark(80.0, 184.0, False)]
    assert mark_in_force(marks, 0.0) == 132.0
    assert mark_in_force(marks, 39.0) == 132.0
    assert mark_in_force(marks, 40.0) == 56.0
    assert mark_in_force(marks, 200.0) == 184.0
    assert mark_in_force(marks[1:], 10.0) is None


def test_a_score_whose_beat_shortens_keeps_every_beat_in_the_tapped_range() -> None:
    """Nine bars of 2/2 (half-note beats), then 4/4 (quarters): 135 half notes a minute would play the
    quarters at 270."""
    beats_q = [2.0 * k for k in range(18)] + [36.0 + k for k in range(60)]
    curve = beats_in_range(TempoCurve(quarter_bpm=270.0), beats_q)
    assert curve.quarter_bpm == pytest.approx(208.0)
    unchanged = TempoCurve(quarter_bpm=150.0)
    assert beats_in_range(unchanged, beats_q) == unchanged
    slow = beats_in_range(TempoCurve(quarter_bpm=50.0), beats_q)
    assert slow.quarter_bpm == pytest.approx(80.0)  # the half notes at 40


def test_a_work_is_the_same_in_every_file_format_and_tune_book_entry() -> None:
    from bench.rhythm_train import _work

    assert _work("beethoven/opus18no1/movement1.krn") == _work("Beethoven/opus18no1/movement1.mxl")
    assert _work("oneills1850/0001-0050.abc#38") == "oneills1850/0001-0050"
    assert _work("mozart/k155/movement2.mxl") != _work("mozart/k155/movement3.mxl")


def test_the_training_pools_hold_no_work_of_any_split() -> None:
    from bench.rhythm_set import every_piece
    from bench.rhythm_train import _classical_pool, _pool, _work

    held = {_work(p.source) for p in every_piece()}
    for pool in ({_work(p) for p in _classical_pool()}, {_work(p) for p in _pool()}):
        assert pool and not pool & held
    # Other encodings of the evaluation's works are in the corpus: the pool must see through them.
    assert "beethoven/opus18no1/movement1" in held
