"""How a beat divides: in two or in three, from the onsets between the tracked beats."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_audio.analysis.pipeline import mono_from_file
from wow_audio.rhythm import Section, analyse_rhythm, section_notation
from wow_audio.rhythm.features import FPS
from wow_audio.rhythm.tatum import MIN_BEATS, beat_profiles, subdivisions, thirds_ratio
from wow_audio.tempo_map import grid_from_click

from tests.support.midi import band, render

F64 = npt.NDArray[np.float64]


def _grid(n: int, period_s: float) -> F64:
    """n beats period_s apart from 0.5 s [s]."""
    return np.asarray(0.5 + period_s * np.arange(n), dtype=np.float64)


def _onsets(beats_s: np.ndarray, parts: tuple[float, ...], level: float = 0.5) -> np.ndarray:
    """An onset activation [1; at FPS]: 1 on every beat, `level` at those fractions of each beat."""
    act = np.zeros(int((beats_s[-1] + 1.0) * FPS))
    period = np.diff(beats_s)
    for b, p in zip(beats_s[:-1], period, strict=True):
        act[round(b * FPS)] = 1.0
        for f in parts:
            act[round((b + f * p) * FPS)] = level
    return act


@settings(max_examples=40, deadline=None)
@given(
    bpm=st.floats(50.0, 150.0),
    jitter_ms=st.floats(0.0, 8.0),
    seed=st.integers(0, 2**16),
)
def test_thirds_divide_in_three_and_halves_or_quarters_in_two(
    bpm: float, jitter_ms: float, seed: int
) -> None:
    """The law at any tempo a beat is played at, with the notes a little off the grid."""
    rng = np.random.default_rng(seed)
    beats = _grid(40, 60.0 / bpm)
    played = beats + rng.normal(0.0, jitter_ms / 1000, len(beats))
    one = np.array([0])
    for parts, want in (((1 / 3, 2 / 3), 3), ((2 / 3,), 3), ((0.5,), 2), ((0.25, 0.5, 0.75), 2)):
        act = _onsets(played, parts)
        ratio = thirds_ratio(beat_profiles(act, beats))
        assert subdivisions(act, beats, one).tolist() == [want], (parts, ratio)


def test_beats_with_nothing_between_them_divide_in_two() -> None:
    beats = _grid(30, 0.5)
    assert subdivisions(_onsets(beats, ()), beats, np.array([0])).tolist() == [2]
    assert subdivisions(np.zeros(2000), beats, np.array([0])).tolist() == [2]  # silence
    assert subdivisions(np.zeros(10), beats[:1], np.array([0])).tolist() == [2]  # one beat: no gap


def test_a_section_overrules_the_track_only_when_it_is_sure_and_long_enough() -> None:
    beats = _grid(97, 0.5)
    act = np.maximum(_onsets(beats[:65], (1 / 3, 2 / 3)), 0.0)
    act = np.concatenate([act[: round(beats[64] * FPS)], _onsets(beats[64:] - beats[64], (0.5,))])
    act = np.pad(act, (0, max(0, round((beats[-1] + 1) * FPS) - len(act))))
    # Two sections in three, then one clearly in two: the whole track says three, the last section two.
    assert subdivisions(act, beats, np.array([0, 32, 64])).tolist() == [3, 3, 2]
    # A stub of a section too short to say anything takes the track's answer.
    assert subdivisions(act, beats, np.array([0, 32, 64, 96 - MIN_BEATS + 1])).tolist() == [3, 3, 2, 3]


@pytest.mark.parametrize(("bpm", "beats_per_bar", "tatums"), [(100.0, 2, 3), (60.0, 3, 3), (120.0, 4, 2)])
def test_a_rendered_band_in_six_eight_divides_its_beats_in_three(
    tmp_path: Path, bpm: float, beats_per_bar: int, tatums: int
) -> None:
    piece = band(
        tmp_path / "song.mid", bpm=bpm, beats_per_bar=beats_per_bar, bars=int(30 * bpm / 60 / beats_per_bar),
        tatums=tatums,
    )  # fmt: skip
    mono, sr = mono_from_file(render(piece.midi, tmp_path / "song.wav"))
    r = analyse_rhythm(mono, sr)
    assert r.main_beats_per_bar == beats_per_bar
    assert {s.subdivision for s in r.sections} == {tatums}


def test_a_beat_in_three_is_written_as_three_eighths_and_a_beat_in_two_as_a_quarter() -> None:
    beats = _grid(10, 0.5)
    sections = [Section(0.0, 2.5, 120.0, 2, 1.0, 2), Section(2.5, 5.0, 120.0, 2, 1.0, 3)]
    units, subs = section_notation(beats, sections)
    assert units.tolist() == [4] * 4 + [8] * 6 and subs.tolist() == [2] * 4 + [3] * 6
    units, subs = section_notation(beats, [])  # no sections told
    assert set(units.tolist()) == {4} and set(subs.tolist()) == {2}


def test_the_grid_taken_from_a_click_track_in_six_eight_keeps_its_notation(tmp_path: Path) -> None:
    piece = band(tmp_path / "jig.mid", bpm=100.0, beats_per_bar=2, bars=25, tatums=3)
    mono, sr = mono_from_file(render(piece.midi, tmp_path / "jig.wav"))
    g = grid_from_click(mono, sr)
    assert {(s.beats_per_bar, s.beat_unit, s.subdivision) for s in g.segments} == {(2, 8, 3)}


@pytest.mark.parametrize(("backend", "tatums"), [("librosa", 3), ("librosa", 2)])
def test_a_backend_that_does_not_tell_the_division_gets_it_from_the_onsets(
    tmp_path: Path, backend: str, tatums: int
) -> None:
    from wow_audio.rhythm.backends import beat_division, get_backend

    piece = band(tmp_path / "jig.mid", bpm=100.0, beats_per_bar=2, bars=25, tatums=tatums)
    mono, sr = mono_from_file(render(piece.midi, tmp_path / "jig.wav"))
    assert beat_division(mono, sr, np.asarray(piece.beats_s)) == tatums
    r = get_backend(backend).run(mono, sr)
    assert [s.subdivision for s in r.sections] == [beat_division(mono, sr, r.beats_s)]
