"""The artist's grid: segments make the beats, anchors warp them, and a tracked grid round-trips."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError
from wow_proto.grid import (
    GridAnchor,
    GridError,
    GridMap,
    GridSegment,
    grid_beats,
    grid_from_beats,
    tatum_times,
)


def test_segments_change_tempo_and_meter_from_a_bar_on() -> None:
    g = GridMap(
        segments=[
            GridSegment(start_s=1.0, tempo_bpm=120, beats_per_bar=4),
            GridSegment(start_s=9.0, tempo_bpm=90, beats_per_bar=3),
        ]
    )
    b = grid_beats(g, 14.0)
    beats = np.array(b.beats_s)
    assert beats[0] == pytest.approx(0.0) and b.beat_positions[:3] == [3, 4, 1]  # a two-beat pickup
    assert np.allclose(np.diff(beats[beats < 9.0]), 0.5)
    assert np.allclose(np.diff(beats[beats >= 9.0]), 60 / 90)
    downs = beats[np.array(b.beat_positions) == 1]
    assert list(downs) == pytest.approx([1.0, 3.0, 5.0, 7.0, 9.0, 11.0, 13.0])
    assert b.bar_numbers[beats.tolist().index(9.0)] == 5


def test_one_anchor_nudges_the_grid_and_two_warp_between_them() -> None:
    g = GridMap(segments=[GridSegment(start_s=1.0, tempo_bpm=120, beats_per_bar=4)])
    nudged = grid_beats(g.model_copy(update={"anchors": [GridAnchor(beat=0, t_s=1.02)]}), 5.0)
    assert np.allclose(np.diff(nudged.beats_s), 0.5) and nudged.beats_s[2] == pytest.approx(1.02)
    warped = g.model_copy(
        update={
            "anchors": [GridAnchor(beat=0, t_s=1.0), GridAnchor(beat=4, t_s=3.2), GridAnchor(beat=8, t_s=5.0)]
        }
    )
    w = np.array(grid_beats(warped, 6.0).beats_s)
    first = int(np.flatnonzero(np.isclose(w, 1.0))[0])
    assert w[first + 4] == pytest.approx(3.2)  # the dragged beat
    assert np.allclose(np.diff(w[first : first + 5]), 0.55)  # its neighbours stretch with it
    assert np.allclose(np.diff(w[first + 4 : first + 9]), 0.45)
    assert np.allclose(np.diff(w[first + 8 :]), 0.5)  # beyond the last anchor the tempo is the segment's


def test_bad_grids_are_refused() -> None:
    seg = GridSegment(start_s=1.0, tempo_bpm=120, beats_per_bar=4)
    with pytest.raises(ValidationError, match="increasing time order"):
        GridMap(segments=[seg, seg])
    with pytest.raises(ValidationError, match="increasing"):
        GridMap(segments=[seg], anchors=[GridAnchor(beat=4, t_s=3.0), GridAnchor(beat=2, t_s=4.0)])
    with pytest.raises(ValidationError):
        GridSegment(start_s=0.0, tempo_bpm=0.0, beats_per_bar=4)


@pytest.mark.parametrize("start_s", [1e9, -1e9, float("nan")])
def test_a_grid_time_past_a_day_is_refused_on_the_wire(start_s: float) -> None:
    """At 1e9 s the grid once built 6.7e9 pickup beats before it refused them."""
    with pytest.raises(ValidationError):
        GridSegment(start_s=start_s, tempo_bpm=400, beats_per_bar=4)


@pytest.mark.parametrize(
    ("start_s", "why"), [(86_400.0, "before its first downbeat"), (-86_400.0, "more than")]
)
def test_a_grid_of_too_many_beats_is_refused_before_any_is_made(start_s: float, why: str) -> None:
    grid = GridMap(segments=[GridSegment(start_s=start_s, tempo_bpm=400, beats_per_bar=4)])
    with pytest.raises(GridError, match=why):
        grid_beats(grid, 600.0)


@settings(max_examples=100, deadline=None)
@given(
    ibi=st.lists(st.floats(0.25, 1.2), min_size=6, max_size=60),
    meter=st.integers(2, 7),
    phase=st.integers(0, 6),
    start=st.floats(0.0, 3.0),
)
def test_a_tracked_grid_round_trips_through_the_grid_model(
    ibi: list[float], meter: int, phase: int, start: float
) -> None:
    beats = start + np.concatenate([[0.0], np.cumsum(ibi)])
    pos = (np.arange(len(beats)) + phase) % meter + 1
    g = grid_from_beats(beats, pos, np.full(len(beats), meter))
    made = grid_beats(g, float(beats[-1]) + 1e-6)
    # The grid also extends back to the track's start (a pickup): the tracked span is reproduced exactly.
    got = np.array(made.beats_s)
    inside = got >= beats[0] - 1e-6
    assert np.allclose(got[inside], beats, atol=1e-5)
    assert np.array(made.beat_positions)[inside].tolist() == pos.tolist()
    assert np.all(np.diff(got) > 0) and got[0] >= 0


@settings(max_examples=80, deadline=None)
@given(
    gaps=st.lists(st.floats(0.05, 2.0), min_size=1, max_size=40),
    threes=st.lists(st.booleans(), max_size=45),
)
def test_tatums_keep_every_beat_and_divide_each_gap_evenly(gaps: list[float], threes: list[bool]) -> None:
    beats = np.concatenate([[1.0], 1.0 + np.cumsum(gaps)])
    told = [3 if t else 2 for t in threes]  # may be shorter or longer than the beats: the rest in two
    parts = [(told[i] if i < len(told) else 2) for i in range(len(gaps))]
    out = tatum_times(beats, told)
    assert len(out) == sum(parts) + 1 and np.all(np.diff(out) > 0)
    starts = np.concatenate([[0], np.cumsum(parts)])
    assert np.allclose(out[starts], beats)  # every beat is a tatum
    for i, n in enumerate(parts):
        assert np.allclose(np.diff(out[starts[i] : starts[i + 1] + 1]), gaps[i] / n)


def test_a_six_eight_segment_divides_its_beats_in_three_and_a_four_four_one_in_two() -> None:
    g = GridMap(
        segments=[
            GridSegment(start_s=1.0, tempo_bpm=120, beats_per_bar=4),
            GridSegment(start_s=5.0, tempo_bpm=60, beats_per_bar=2, beat_unit=8, subdivision=3),
        ]
    )
    b = grid_beats(g, 9.0)
    by_time = dict(zip(b.beats_s, b.tatums, strict=True))
    assert by_time[0.5] == 2 and by_time[4.5] == 2 and by_time[5.0] == 3 and by_time[8.0] == 3
    t = tatum_times(np.array(b.beats_s), b.tatums)
    assert np.allclose(t[(t >= 5.0) & (t < 6.01)], [5.0, 5 + 1 / 3, 5 + 2 / 3, 6.0])
    assert np.allclose(t[(t >= 4.0) & (t < 5.01)], [4.0, 4.25, 4.5, 4.75, 5.0])
