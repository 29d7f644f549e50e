"""The rhythm tracker on rendered multi-instrument music in several meters, on noise, and its backends."""

from __future__ import annotations

from pathlib import Path

import mir_eval
import numpy as np
import pytest
from wow_audio.analysis.pipeline import mono_from_file
from wow_audio.rhythm import analyse_rhythm
from wow_audio.rhythm.backends import BACKENDS, UnknownBackendError, get_backend

from tests.support.midi import band, render


def _scores(
    piece_beats: np.ndarray, piece_downs: np.ndarray, beats: np.ndarray, downs: np.ndarray
) -> tuple[float, float]:
    trim = mir_eval.beat.trim_beats
    return (
        mir_eval.beat.f_measure(trim(piece_beats), trim(beats)),
        mir_eval.beat.f_measure(trim(piece_downs), trim(downs)),
    )


@pytest.mark.parametrize(
    ("bpm", "meter"),
    [(100.0, 4), (132.0, 3), (90.0, 5), (150.0, 4), (110.0, 2)],
)
def test_beats_downbeats_and_meter_of_a_rendered_band(tmp_path: Path, bpm: float, meter: int) -> None:
    piece = band(tmp_path / "song.mid", bpm=bpm, beats_per_bar=meter, bars=int(30 * bpm / 60 / meter))
    mono, sr = mono_from_file(render(piece.midi, tmp_path / "song.wav"))
    r = analyse_rhythm(mono, sr)
    beat_f, down_f = _scores(piece.beats_s, piece.downbeats_s, r.beats_s, r.downbeats_s)
    assert r.steady
    assert beat_f >= 0.9, beat_f
    assert down_f >= 0.8, down_f
    assert r.main_beats_per_bar == meter
    assert r.tempo_bpm == pytest.approx(bpm, rel=0.04)
    matched = [b - piece.beats_s[np.argmin(np.abs(piece.beats_s - b))] for b in r.beats_s]
    assert abs(float(np.median(matched))) <= 0.02  # the calibrated chain is on time
    assert all(0.0 <= s.confidence <= 1.0 for s in r.sections)


def test_noise_and_a_pad_have_no_pulse_and_get_no_grid() -> None:
    sr = 22_050
    rng = np.random.default_rng(1)
    t = np.arange(sr * 20) / sr
    for signal in (
        rng.normal(0, 0.1, len(t)),
        0.2 * np.sin(2 * np.pi * 220 * t) * (0.5 + 0.5 * np.sin(2 * np.pi * 0.05 * t)),
        np.zeros(len(t)),
    ):
        r = analyse_rhythm(signal.astype(np.float32), sr)
        assert not r.steady
        assert len(r.beats_s) == 0 and r.tempo_bpm == 0.0
        assert r.sections and r.sections[0].confidence == 0.0


def test_very_short_audio_is_handled() -> None:
    r = analyse_rhythm(np.zeros(1000, np.float32), 22_050)
    assert not r.steady and len(r.beats_s) == 0


def test_backends_state_their_licence_and_unknown_ones_are_refused() -> None:
    assert BACKENDS["wow"].licence.startswith("MIT")
    assert "ISC" in BACKENDS["librosa"].licence
    with pytest.raises(UnknownBackendError, match="choose one of"):
        get_backend("madmom-nc")


def test_without_the_network_the_flux_chain_still_tracks(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from wow_audio.rhythm import model

    monkeypatch.setattr(model, "available", lambda: False)
    piece = band(tmp_path / "song.mid", bpm=120.0, beats_per_bar=4, bars=14)
    mono, sr = mono_from_file(render(piece.midi, tmp_path / "song.wav"))
    r = analyse_rhythm(mono, sr)
    beat_f, down_f = _scores(piece.beats_s, piece.downbeats_s, r.beats_s, r.downbeats_s)
    assert beat_f >= 0.9 and down_f >= 0.8 and r.main_beats_per_bar == 4


def test_a_silent_stretch_keeps_the_grid_either_side_and_is_less_sure(tmp_path: Path) -> None:
    piece = band(tmp_path / "song.mid", bpm=120.0, beats_per_bar=4, bars=16)
    mono, sr = mono_from_file(render(piece.midi, tmp_path / "song.wav"))
    cut = (np.arange(len(mono)) >= 12 * sr) & (np.arange(len(mono)) < 20 * sr)
    mono = np.where(cut, 0.0, mono).astype(np.float32)  # 8 s of silence, two bars either side kept
    r = analyse_rhythm(mono, sr)
    heard = (piece.beats_s < 11.5) | (piece.beats_s > 20.5)
    beat_f, _ = _scores(
        piece.beats_s[heard],
        piece.downbeats_s,
        r.beats_s[(r.beats_s < 11.5) | (r.beats_s > 20.5)],
        r.downbeats_s,
    )
    assert beat_f >= 0.9
    inside = (r.beats_s > 13.0) & (r.beats_s < 19.0)
    assert r.steady and inside.any()
    # Each beat's confidence follows the pulse under it: lower across the silence than where music plays.
    assert float(np.median(r.confidence[inside])) < float(np.median(r.confidence[~inside]))


def test_the_madmom_extra_runs_when_installed_and_says_how_to_install_it_when_not() -> None:
    from wow_audio.rhythm.backends import BackendUnavailableError, _import_madmom

    backend = get_backend("madmom")
    assert "non-commercial" in backend.licence
    signal = np.zeros(22_050 * 6, np.float32)
    signal[:: 22_050 // 2] = 1.0  # clicks at 120 BPM
    try:
        _import_madmom()
    except BackendUnavailableError:
        with pytest.raises(BackendUnavailableError, match=r"--extra madmom.*non-commercial"):
            backend.run(signal, 22_050)
        return
    r = backend.run(signal, 22_050)
    assert r.tempo_bpm == pytest.approx(120.0, rel=0.05)
