"""The audio pipeline on real, generated files: rhythm and bands land where the signal has them, every
result equals the plain librosa pipeline's, and bad files are refused with a reason."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import soundfile as sf
from hypothesis import given
from hypothesis import strategies as st
from wow_audio.analysis.bands import BandError, PeakQuery, band_peaks, band_range
from wow_audio.analysis.decode import AudioRejectedError, decode, probe
from wow_audio.analysis.pipeline import Features, analyze, mono_from_file

from bench.audio_reference import reference_analyze
from tests.support.audio import write_click_track

BEAT_S = 0.5


@pytest.fixture(scope="module")
def click(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_click_track(tmp_path_factory.mktemp("audio") / "click.wav", duration_s=24.0)


@pytest.fixture(scope="module")
def feats(click: Path) -> Features:
    mono, sr = mono_from_file(click)
    return analyze(mono, sr)


def _near_grid(times: np.ndarray, offset: float, tol: float = 0.03) -> bool:
    phase = np.mod(times - offset, BEAT_S)
    return bool(np.all(np.minimum(phase, BEAT_S - phase) <= tol))


def test_tempo_and_beats_match_the_click_track(feats: Features) -> None:
    assert feats.tempo_bpm == pytest.approx(120.0, abs=0.5)
    assert len(feats.beats_s) >= 40
    assert _near_grid(feats.beats_s, 0.5)


def test_downbeats_are_the_loud_beats_every_bar(feats: Features) -> None:
    assert _near_grid(feats.downbeats_s, 0.5)
    assert np.allclose(np.diff(feats.downbeats_s), 2.0, atol=0.03)
    assert feats.downbeats_s[0] == pytest.approx(0.5, abs=0.03)
    assert set(feats.beat_positions.tolist()) == {1, 2, 3, 4}


def test_band_peaks_land_on_beats_and_off_beats(feats: Features) -> None:
    q = PeakQuery(height=0.3, distance_s=0.3)
    bass, _ = band_peaks(feats.bands["bass"], feats.frame_rate_hz, q)
    hats, _ = band_peaks(feats.bands["presence"], feats.frame_rate_hz, q)
    assert len(bass) >= 40 and _near_grid(bass, 0.5)
    assert len(hats) >= 40 and _near_grid(hats, 0.75)


def test_features_are_normalised_and_aligned(feats: Features) -> None:
    n = len(feats.frame_times_s)
    for arr in (
        feats.rms,
        feats.spectral_centroid_hz,
        feats.spectral_rolloff_hz,
        feats.zero_crossing_rate,
        feats.onset_envelope,
        *feats.bands.values(),
    ):
        assert arr.shape == (n,)
    assert feats.onset_envelope.max() == pytest.approx(1.0)
    assert all(b.max() == pytest.approx(1.0) for b in feats.bands.values())
    assert np.all((feats.onset_strength >= 0) & (feats.onset_strength <= 1))


def test_every_feature_equals_the_plain_librosa_pipeline(click: Path, feats: Features) -> None:
    """Frame features and onsets equal librosa's; the beats come from another tracker (wow_audio.rhythm,
    scored against real scores in bench/rhythm.py), and the sections follow the beats."""
    ref = reference_analyze(click)
    assert feats.tempo_bpm == pytest.approx(ref["tempo_bpm"], rel=0.01)
    assert np.allclose(feats.onsets_s, ref["onsets_s"])
    for name in (
        "onset_envelope",
        "rms",
        "spectral_centroid_hz",
        "spectral_rolloff_hz",
        "zero_crossing_rate",
    ):
        assert np.allclose(getattr(feats, name), ref[name], rtol=1e-4, atol=1e-5), name
    for band, env in ref["bands"].items():
        assert np.allclose(feats.bands[band], env, rtol=1e-4, atol=1e-5), band


@pytest.mark.parametrize(("fmt", "ext"), [("FLAC", "flac"), ("OGG", "ogg"), ("MP3", "mp3")])
def test_compressed_formats_decode(tmp_path: Path, fmt: str, ext: str) -> None:
    path = write_click_track(tmp_path / f"click.{ext}", fmt=fmt, duration_s=4.0)
    d = decode(path)
    assert d.sample_rate_hz == 48_000
    assert d.duration_s == pytest.approx(4.0, abs=0.1)


def test_bad_files_are_refused_with_a_reason(tmp_path: Path) -> None:
    empty = tmp_path / "empty.wav"
    empty.write_bytes(b"")
    text = tmp_path / "notes.wav"
    text.write_text("this is not audio\n" * 100)
    silent = tmp_path / "silent.wav"
    sf.write(str(silent), np.zeros((48_000, 2), np.float32), 48_000)
    good = write_click_track(tmp_path / "good.wav", duration_s=3.0)
    cut = tmp_path / "cut.wav"
    cut.write_bytes(good.read_bytes()[: len(good.read_bytes()) // 2])
    cases = {empty: "empty", text: "not-audio", silent: "silent", cut: "truncated"}
    for path, reason in cases.items():
        with pytest.raises(AudioRejectedError) as err:
            decode(path)
        assert err.value.reason == reason, path.name
    with pytest.raises(AudioRejectedError) as err:
        probe(good, max_duration_s=2.0)
    assert err.value.reason == "too-long"


@pytest.mark.parametrize("fmt", ["WAV", "RF64", "W64", "AIFF"])
@pytest.mark.parametrize("kept", [0.3, 0.9, 0.999])
def test_a_cut_off_chunked_file_is_refused_not_read_as_shorter_audio(
    tmp_path: Path, fmt: str, kept: float
) -> None:
    """libsndfile counts frames from what is present, so a cut-off RF64 or Wave64 file (WAV past 4 GB, a
    DAW's long bounce) read as shorter audio, and the show lost its end. The sample chunk's own size
    (RF64's in its ds64 chunk, Wave64's in a 64-bit GUID chunk) says it was cut."""
    whole = tmp_path / f"whole.{fmt.lower()}"
    x = np.random.default_rng(1).uniform(-0.5, 0.5, (22_050 * 3, 2)).astype(np.float32)
    sf.write(str(whole), x, 22_050, format=fmt, subtype="PCM_16")
    assert decode(whole).duration_s == pytest.approx(3.0)
    raw = whole.read_bytes()
    cut = tmp_path / f"cut.{fmt.lower()}"
    cut.write_bytes(raw[: int(len(raw) * kept)])
    assert sf.info(str(cut)).format == fmt  # libsndfile itself takes it for audio
    with pytest.raises(AudioRejectedError) as err:
        probe(cut)
    assert err.value.reason == "truncated"


@given(
    st.sampled_from([b"RIFF\0\0\0\0WAVE", b"RF64\xff\xff\xff\xffWAVE", b"FORM\0\0\0\0AIFF"]),
    st.binary(max_size=200),
)
def test_the_chunk_walk_survives_any_header(magic: bytes, rest: bytes) -> None:
    """Whatever follows a container's magic, the walk ends with an answer, never an exception."""
    from wow_audio.analysis.decode import W64_GUID_TAIL, W64_RIFF, _riff_data_end, _w64_data_end

    end = _riff_data_end(magic + rest)
    assert end is None or end >= 12
    w64 = _w64_data_end(W64_RIFF + bytes(8) + b"wave" + W64_GUID_TAIL + rest)
    assert w64 is None or w64 >= 40


def test_band_ranges() -> None:
    assert band_range("bass", None, None, 24_000) == (60.0, 250.0)
    assert band_range("custom", 100.0, 300.0, 24_000) == (100.0, 300.0)
    for args in (("nope", None, None), (None, 300.0, 100.0), (None, 30_000.0, 31_000.0), (None, None, 10.0)):
        with pytest.raises(BandError):
            band_range(args[0], args[1], args[2], 24_000)


def _ogg(path: Path, seconds: float, sr: int = 44_100) -> Path:
    t = np.arange(int(sr * seconds)) / sr
    y = (0.3 * np.sin(2 * np.pi * 440 * t) * (1 + np.sin(t))).astype(np.float32)
    with sf.SoundFile(str(path), "w", sr, 1, format="OGG") as fh:
        for i in range(0, len(y), 4096):  # libsndfile's Vorbis encoder wants small writes
            fh.write(y[i : i + 4096])
    return path


def test_a_cut_short_ogg_is_refused_saying_what_was_decodable(tmp_path: Path) -> None:
    """The finding: the first third of an OGG file was analysed and compiled with no warning. libsndfile
    decodes such a file happily; only its missing end-of-stream page says it was cut."""
    from wow_audio.intake import check_file, ogg_has_end_of_stream

    whole = _ogg(tmp_path / "whole.ogg", 40.0)
    assert ogg_has_end_of_stream(whole)
    assert check_file(whole, 600).duration_s == pytest.approx(40.0, abs=0.05)
    raw = whole.read_bytes()
    for fraction in (1 / 3, 1 / 2, 0.9):
        cut = tmp_path / f"cut-{fraction:.2f}.ogg"
        cut.write_bytes(raw[: int(len(raw) * fraction)])
        with pytest.raises(AudioRejectedError) as err:
            check_file(cut, 600)
        assert err.value.reason == "truncated" and "decodable" in str(err.value), fraction


def test_a_failing_flac_write_is_our_error_not_a_damaged_upload(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The master is checked in the decode that re-encodes it: a write that fails (a full disk) must not be
    reported as damage to the client's file, and leaves no partial FLAC."""
    from wow_audio.intake import kept_file

    master = tmp_path / "m.aiff"
    sf.write(str(master), np.full((22_050, 2), 0.3, np.float32), 22_050, format="AIFF", subtype="PCM_16")

    def full_disk(self: sf.SoundFile, data: object) -> None:
        raise sf.LibsndfileError(1, "No space left on device: ")

    monkeypatch.setattr(sf.SoundFile, "write", full_disk)
    with pytest.raises(OSError, match="writing the FLAC failed"):
        kept_file(master, 600)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.aiff"]
