"""The rhythm tracker on rendered multi-instrument music in several meters, on noise, and its backends."""

from __future__ import annotations

from pathlib import Path

import mir_eval
import numpy as np
import pytest
from wow_audio.analysis.pipeline import mono_from_file
from wow_audio.rhythm import MIN_PERIODICITY, NET_MIN_BEAT_LEVEL, analyse_rhythm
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
    assert r.pulse is not None and r.pulse.periodicity >= 3 * MIN_PERIODICITY  # far from the noise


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


def _random_clicks(rate_hz: float, duration_s: float, sr: int, seed: int) -> np.ndarray:
    """Decaying clicks at Poisson instants over a faint hiss: rain on a roof, applause, crackle."""
    rng = np.random.default_rng(seed)
    n = int(duration_s * sr)
    impulses = np.where(rng.random(n) < rate_hz / sr, rng.normal(0.0, 0.5, n), 0.0)
    return np.convolve(impulses, np.exp(-np.arange(300) / 40.0), "same") + 0.01 * rng.normal(0.0, 1.0, n)


@pytest.mark.parametrize("rate_hz", [5.0, 10.0, 30.0])
def test_random_clicks_get_no_invented_grid(rate_hz: float) -> None:
    """The network answers each click as an onset, and a decoder that may change tempo at every beat lines
    its beats up on enough of them to pass the level test (which alone called these steady); what they
    lack is periodicity at the beat."""
    sr = 22_050
    r = analyse_rhythm(_random_clicks(rate_hz, 40.0, sr, seed=3).astype(np.float32), sr)
    assert not r.steady and len(r.beats_s) == 0 and r.tempo_bpm == 0.0
    assert r.pulse is not None and r.pulse.periodicity < MIN_PERIODICITY
    assert r.pulse.level >= NET_MIN_BEAT_LEVEL, "the level test alone would have invented a grid"


@pytest.mark.parametrize(
    ("level", "periodicity", "heard"),
    [
        (0.40, 0.11, True),  # strong on the beats and periodic at them
        (0.30, 0.13, True),  # a quiet lead sheet: weaker, and clearly periodic
        (0.30, 0.11, False),  # weaker and only a little periodic: as some gusts of noise are
        (0.24, 0.30, False),  # as weak on its beats as 20 s of noise, however periodic
        (0.50, 0.05, False),  # random clicks: strong wherever the tracker puts a beat, periodic nowhere
    ],
)
def test_a_pulse_is_strong_and_periodic_or_clearly_periodic(
    level: float, periodicity: float, heard: bool
) -> None:
    from wow_audio.rhythm import PulseEvidence

    assert PulseEvidence(level, periodicity).heard is heard


def test_a_stretch_of_random_clicks_inside_a_song_is_a_section_of_low_confidence(tmp_path: Path) -> None:
    """Clicks where the middle eight bars were: the clicks are strong and sharp on the beats a decoder
    lines up on them, so only their lack of periodicity tells that section's listener there is no beat."""
    piece = band(tmp_path / "song.mid", bpm=120.0, beats_per_bar=4, bars=24)
    mono, sr = mono_from_file(render(piece.midi, tmp_path / "song.wav"))
    t = np.arange(len(mono)) / sr
    middle = (t >= 16.4) & (t < 32.4)
    clicks = _random_clicks(5.0, len(mono) / sr, sr, seed=4)[: len(mono)]
    mono = np.where(middle, clicks * np.abs(mono).max() / np.abs(clicks).max(), mono).astype(np.float32)
    r = analyse_rhythm(mono, sr)
    assert r.steady

    def sure_at(time_s: float) -> float:
        return next(s.confidence for s in r.sections if s.start_s <= time_s < s.end_s)

    before, inside, after = sure_at(8.0), sure_at(24.0), sure_at(40.0)
    assert inside < 0.5 * min(before, after), (before, inside, after)


def test_periodicity_is_high_at_a_pulse_trains_period_and_low_on_random_spikes() -> None:
    from wow_audio.rhythm.beats import global_acf, periodicity

    rng = np.random.default_rng(0)
    n, period = 3000, 50  # 30 s at 100 frames a second, a beat every 0.5 s
    train = np.zeros(n)
    train[::period] = 1.0
    spikes = (rng.random(n) < 1.0 / period).astype(np.float64)
    assert periodicity(global_acf(train), period) > 0.8
    assert periodicity(global_acf(spikes), period) < MIN_PERIODICITY
    assert periodicity(global_acf(train), 0.0) == 0.0


def test_a_stretch_is_judged_from_the_tracks_own_windows() -> None:
    """Half a track at one beat period and half at another: the windows centred in each half are periodic
    at that half's beat, and all of them together are what the whole-track ACF is."""
    from wow_audio.rhythm.beats import global_acf, periodicity, windowed_acf

    n, half = 6000, 3000  # 60 s: a beat every 0.5 s, then every 0.7 s
    train = np.zeros(n)
    train[0:half:50] = 1.0
    train[half:n:70] = 1.0
    windows = windowed_acf(train)
    assert windows.n_frames == n
    np.testing.assert_array_equal(windows.mean(), global_acf(train))
    first, second = windows.mean(0, half - 400), windows.mean(half + 400, n)
    assert periodicity(first, 50) > 0.8 and periodicity(second, 70) > 0.8
    assert periodicity(first, 70) < 0.2 and periodicity(second, 50) < 0.2
    assert windows.mean(n, n + 100).shape == first.shape  # past the end: no windows, no error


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


def test_the_default_network_is_the_mean_of_the_ensembles_two(monkeypatch: pytest.MonkeyPatch) -> None:
    from wow_audio.rhythm import model

    bands = np.random.default_rng(3).random((102, 600)).astype(np.float32)
    nets = [model.load_weights(p) for p in model.MODEL_PATHS]
    assert len(nets) == 2 and not np.array_equal(nets[0]["out.weight"], nets[1]["out.weight"])
    each = [model.activations(bands, w) for w in nets]
    beat, down = model.activations(bands)
    np.testing.assert_allclose(beat, (each[0][0] + each[1][0]) / 2, rtol=1e-5)
    np.testing.assert_allclose(down, (each[0][1] + each[1][1]) / 2, rtol=1e-5)
    assert model.available()
    monkeypatch.setattr(model, "MODEL_PATHS", (model.MODEL_PATH, model.MODEL_PATH.with_name("absent.npz")))
    assert not model.available()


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


def _peaks_every(period_s: float, duration_s: float = 20.0) -> np.ndarray:
    from wow_audio.rhythm.features import FPS

    act = np.zeros(int(duration_s * FPS))
    act[:: round(period_s * FPS)] = 0.9
    return act


@pytest.mark.parametrize(
    ("pulse_s", "expect_doubled"), [(0.5, True), (0.3, True), (0.24, False), (0.2, False)]
)
def test_a_half_tempo_lock_is_doubled_but_never_past_the_trackers_fastest_tempo(
    pulse_s: float, expect_doubled: bool
) -> None:
    """Beats on every other peak of an even pulse: doubled to 120 or 200 BPM; at 250 or 300 BPM the
    "missed" peaks are subdivisions of a beat that is already fast (the tracker's range stops at MAX_BPM)."""
    from wow_audio.rhythm import undouble
    from wow_audio.rhythm.beats import MAX_BPM

    act = _peaks_every(pulse_s)
    beats = np.arange(2, int(18.0 / (2 * pulse_s)), dtype=np.float64) * 2 * pulse_s
    times, salience = undouble(act, beats)
    assert (len(times) > 1.9 * len(beats)) is expect_doubled
    assert 60.0 / float(np.median(np.diff(times))) <= MAX_BPM
    assert len(salience) == len(times)


def test_no_beats_before_the_music_starts_or_after_it_has_rung_out(tmp_path: Path) -> None:
    """3 s of silence before a band and 6 s after it: the grid covers the music, not the silences."""
    piece = band(tmp_path / "song.mid", bpm=132.0, beats_per_bar=4, bars=12)
    mono, sr = mono_from_file(render(piece.midi, tmp_path / "song.wav"))
    lead_s = 3.0
    mono = np.concatenate([np.zeros(int(lead_s * sr)), mono, np.zeros(6 * sr)]).astype(np.float32)
    r = analyse_rhythm(mono, sr)
    truth = piece.beats_s + lead_s
    beat_f, _ = _scores(truth, piece.downbeats_s + lead_s, r.beats_s, r.downbeats_s)
    assert beat_f >= 0.9
    period_s = 60.0 / 132.0
    assert r.beats_s[0] >= truth[0] - 0.1
    assert r.beats_s[-1] <= truth[-1] + period_s + 0.07


def test_within_sound_keeps_a_break_inside_the_music() -> None:
    from wow_audio.rhythm import within_sound
    from wow_audio.rhythm.features import FPS

    onsets = np.zeros(int(30 * FPS))
    onsets[int(2 * FPS) : int(10 * FPS) : 50] = 1.0  # music 2–10 s, a break, music 20–26 s
    onsets[int(20 * FPS) : int(26 * FPS) : 50] = 1.0
    beats = np.arange(0.0, 30.0, 0.5)
    kept = within_sound(beats, onsets)
    assert kept[0] == 2.0
    assert kept[-1] <= 25.5 + 0.5
    assert np.any((kept > 11.0) & (kept < 19.0))


def test_the_beat_after_the_last_note_runs_on_at_the_grids_tempo() -> None:
    """Past the last note there is no onset to place a beat on: a ripple of the activation in the ring-out
    (the tracker put one 37 ms early on a click track) must not move it off the grid."""
    from wow_audio.rhythm import within_sound
    from wow_audio.rhythm.features import FPS

    onsets = np.zeros(int(30 * FPS))
    onsets[int(2 * FPS) : int(23.5 * FPS) + 1 : 50] = 1.0  # clicks every 0.5 s, the last at 23.5 s
    beats = np.concatenate([np.arange(2.0, 23.6, 0.5), [23.963]])
    kept = within_sound(beats, onsets)
    assert kept[-2] == pytest.approx(23.5)
    assert kept[-1] == pytest.approx(24.0)
    np.testing.assert_allclose(np.diff(kept), 0.5)


def _eighths_with_bars(
    n_frames: int, eighth_s: float, bar_down: float, half_down: float
) -> tuple[np.ndarray, np.ndarray]:
    """Network activations for a kit at a quarter of 2 × eighth_s: the beat activation fires on every
    eighth (a little more on the quarters), the downbeat activation on the bar (every eight eighths) and,
    at `half_down`, on the half-bar."""
    from wow_audio.rhythm.features import FPS

    beat = np.full(n_frames, 0.01, dtype=np.float32)
    down = np.full(n_frames, 0.01, dtype=np.float32)
    step = eighth_s * FPS
    for k in range(int(n_frames / step)):
        f = round(k * step)
        beat[f] = 0.9 if k % 2 == 0 else 0.75
        down[f] = bar_down if k % 8 == 0 else half_down if k % 4 == 0 else 0.01
    return beat, down


@pytest.mark.parametrize(("half_down", "unsplit"), [(0.3, True), (0.9, False)])
def test_half_bars_of_a_kits_eighths_become_bars_of_its_quarters(
    monkeypatch: pytest.MonkeyPatch, half_down: float, unsplit: bool
) -> None:
    """Tracked on the eighths (200 BPM), the bar decoder counts bars of 4 eighths. Where the downbeats
    alternate strong and weak (the network hears the bar of 8), the beats are every second eighth from
    the quarters, at 100 BPM, in bars of 4 from the strong downbeats; where they do not, the grid stays."""
    from wow_audio.rhythm import analyse_features, model
    from wow_audio.rhythm.features import rhythm_features

    sr, eighth_s = 22050, 0.3
    mono = np.zeros(int(30 * sr), dtype=np.float32)
    for t in np.arange(0.0, 29.5, eighth_s):
        mono[int(t * sr) : int(t * sr) + 200] = np.random.default_rng(int(t * 10)).uniform(-0.5, 0.5, 200)
    feats = rhythm_features(mono, sr)
    acts = _eighths_with_bars(feats.n_frames, eighth_s, 0.9, half_down)
    monkeypatch.setattr(model, "activations", lambda bands, weights=None: acts)
    r = analyse_features(feats)
    assert r.steady and r.main_beats_per_bar == 4
    bar_s = np.diff(r.downbeats_s)
    if unsplit:
        assert r.tempo_bpm == pytest.approx(100.0, rel=0.02)
        assert np.median(bar_s) == pytest.approx(8 * eighth_s, rel=0.02)
        # On the quarters, and the bar starts where the network heard it: every 2.4 s from 0.
        assert np.max(np.abs(((r.beats_s + 0.1) % (2 * eighth_s)) - 0.1)) < 0.03
        assert np.max(np.abs(((r.downbeats_s + 0.1) % (8 * eighth_s)) - 0.1)) < 0.03
    else:
        assert r.tempo_bpm == pytest.approx(200.0, rel=0.02)
        assert np.median(bar_s) == pytest.approx(4 * eighth_s, rel=0.02)


def _rock_groove(bpm: float, sr: int, seconds: float = 30.0) -> np.ndarray:
    """A four-beat groove as an accompaniment style plays it: kick on 1 and 3, snare on 2 and 4, hi-hat
    eighths, and a chord with its bass note struck once a bar (C, Am, F, G)."""
    rng = np.random.default_rng(0)
    q = 60.0 / bpm
    y = np.zeros(int(seconds * sr), dtype=np.float32)
    t = np.arange(int(0.3 * sr)) / sr
    kick = np.sin(2 * np.pi * (50 + 60 * np.exp(-t * 30)) * t) * np.exp(-t * 12)
    snare = 0.6 * rng.uniform(-1, 1, len(t)) * np.exp(-t * 25)
    hat = 0.3 * rng.uniform(-1, 1, len(t)) * np.exp(-t * 120)
    chords = [(261.6, 329.6, 392.0, 65.4), (220.0, 261.6, 329.6, 55.0), (174.6, 220.0, 261.6, 87.3)]
    chords.append((196.0, 246.9, 293.7, 98.0))
    bar_t = np.arange(int(4 * q * sr)) / sr

    def add(at_s: float, x: np.ndarray) -> None:
        i = int(at_s * sr)
        n = min(len(x), len(y) - i)
        if n > 0:
            y[i : i + n] += x[:n].astype(np.float32)

    for k in range(int(seconds / q) + 1):
        add(k * q, (kick if k % 2 == 0 else snare) + hat)
        add(k * q + q / 2, hat)
        if k % 4 == 0:
            *upper, root = chords[(k // 4) % 4]
            tones = 0.08 * sum(np.sin(2 * np.pi * f * bar_t) for f in upper) + 0.25 * np.sin(
                2 * np.pi * root * bar_t
            )
            add(k * q, tones * np.exp(-bar_t * 0.7))
    return np.asarray(y / np.max(np.abs(y)), dtype=np.float32)


@pytest.mark.parametrize("with_merge", [True, False])
def test_a_groove_with_a_kick_on_1_and_3_is_counted_in_bars_of_4(
    monkeypatch: pytest.MonkeyPatch, with_merge: bool
) -> None:
    """The kick on the third beat puts downbeat evidence there, and the bar decoder counts bars of 2
    (run without the merge to see it); their downbeats alternate, the chord's bar line against the third
    beat, and the bars become the groove's bars of 4, on the chord changes every 2 s."""
    from wow_audio import rhythm
    from wow_audio.rhythm import analyse_rhythm

    if not with_merge:
        monkeypatch.setattr(rhythm, "merge_bars", lambda evidence, track: None)
    r = analyse_rhythm(_rock_groove(120.0, 22050), 22050)
    assert r.tempo_bpm == pytest.approx(120.0, rel=0.01)
    if with_merge:
        assert r.main_beats_per_bar == 4
        assert np.max(np.abs(((r.downbeats_s + 0.5) % 2.0) - 0.5)) < 0.03
    else:
        assert r.main_beats_per_bar == 2
