"""The feature pipeline, as the choreographers specified it: one STFT (Hann 2048, hop 512) feeds everything.

The plain way calls each librosa feature on the signal, and each recomputes its own STFT or framing. Here the
STFT is computed once, chunk by chunk over frames, and every per-frame feature is taken from each chunk while
it is in memory; only small per-frame results are kept. The frames are exactly librosa's (centred,
zero-padded), so every result equals the plain pipeline's, and a 30-minute track never holds its whole
spectrogram in RAM.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import librosa
import numpy as np
import numpy.typing as npt

from wow_audio.analysis.bands import BANDS_HZ, band_envelope

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
N_FFT = 2048
HOP = 512
CHUNK_FRAMES = 4096
Progress = Callable[[str, float], None]


@dataclass
class Features:
    sample_rate_hz: int
    duration_s: float
    frame_times_s: F64
    rms: F32
    spectral_centroid_hz: F32
    spectral_rolloff_hz: F32
    zero_crossing_rate: F32
    onset_envelope: F32
    """Onset strength per frame, normalised to [0, 1]."""
    bands: dict[str, F32]
    """Unit-peak band energy envelopes."""
    tempo_bpm: float = 0.0
    beats_s: F64 = field(default_factory=lambda: np.zeros(0))
    beat_positions: npt.NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    """Each beat's position in its bar, 1 = downbeat."""
    downbeats_s: F64 = field(default_factory=lambda: np.zeros(0))
    onsets_s: F64 = field(default_factory=lambda: np.zeros(0))
    onset_strength: F64 = field(default_factory=lambda: np.zeros(0))
    """Strength of each detected onset, normalised to [0, 1]."""
    sections_s: F64 = field(default_factory=lambda: np.zeros(0))
    energy_peaks_s: F64 = field(default_factory=lambda: np.zeros(0))

    @property
    def frame_rate_hz(self) -> float:
        return self.sample_rate_hz / HOP


@dataclass
class _Accumulator:
    mel: list[F32] = field(default_factory=list)
    chroma: list[F32] = field(default_factory=list)
    rms: list[F32] = field(default_factory=list)
    centroid: list[F32] = field(default_factory=list)
    rolloff: list[F32] = field(default_factory=list)
    zcr: list[F32] = field(default_factory=list)
    band_sums: dict[str, list[F64]] = field(default_factory=lambda: {k: [] for k in BANDS_HZ})


def n_frames(n_samples: int) -> int:
    return 1 + n_samples // HOP


def spectrogram_chunks(mono: F32, chunk_frames: int = CHUNK_FRAMES):  # type: ignore[no-untyped-def]
    """Yield (first frame, |STFT| chunk of shape (1025, frames)) equal to librosa.stft(mono, center=True)."""
    padded = np.pad(mono, N_FFT // 2, mode="constant")
    window = librosa.filters.get_window("hann", N_FFT, fftbins=True).astype(np.float32)
    total = n_frames(len(mono))
    for first in range(0, total, chunk_frames):
        count = min(chunk_frames, total - first)
        seg = padded[first * HOP : (first + count - 1) * HOP + N_FFT]
        frames = librosa.util.frame(seg, frame_length=N_FFT, hop_length=HOP)
        yield first, np.abs(np.fft.rfft(frames * window[:, None], axis=0)).astype(np.float32)


def time_chunks(mono: F32, mode: str, chunk_frames: int = CHUNK_FRAMES):  # type: ignore[no-untyped-def]
    """Yield centred time-domain frames (2048, frames) in chunks, padded as librosa pads them (rms pads with
    zeros, the zero-crossing rate repeats the edge samples)."""
    padded = np.pad(mono, N_FFT // 2, mode=mode)  # type: ignore[call-overload]
    total = n_frames(len(mono))
    for first in range(0, total, chunk_frames):
        count = min(chunk_frames, total - first)
        seg = padded[first * HOP : (first + count - 1) * HOP + N_FFT]
        yield librosa.util.frame(seg, frame_length=N_FFT, hop_length=HOP)


def _spectral_pass(
    mono: F32, sr: int, acc: _Accumulator, spec_sink: Callable[[int, F32], None] | None
) -> None:
    freqs = librosa.fft_frequencies(sr=sr, n_fft=N_FFT)
    mel_basis = librosa.filters.mel(sr=sr, n_fft=N_FFT).astype(np.float32)
    chroma_basis = librosa.filters.chroma(sr=sr, n_fft=N_FFT, tuning=0.0).astype(np.float32)
    band_masks = {k: (freqs >= lo) & (freqs < hi) for k, (lo, hi) in BANDS_HZ.items()}
    for first, mag in spectrogram_chunks(mono):
        power = mag * mag
        acc.mel.append(mel_basis @ power)
        acc.chroma.append(librosa.util.normalize(chroma_basis @ power, norm=np.inf, axis=0))
        acc.centroid.append(librosa.feature.spectral_centroid(S=mag, sr=sr, freq=freqs)[0])
        acc.rolloff.append(librosa.feature.spectral_rolloff(S=mag, sr=sr, freq=freqs, roll_percent=0.85)[0])
        for name, mask in band_masks.items():
            acc.band_sums[name].append(mag[mask].sum(axis=0, dtype=np.float64))
        if spec_sink is not None:
            spec_sink(first, mag)


def _time_pass(mono: F32, acc: _Accumulator) -> None:
    for frames in time_chunks(mono, "constant"):
        acc.rms.append(np.sqrt(np.mean(np.abs(frames) ** 2, axis=0)).astype(np.float32))
    for frames in time_chunks(mono, "edge"):
        crossings = librosa.zero_crossings(frames, axis=0, pad=False)
        acc.zcr.append(np.mean(crossings, axis=0).astype(np.float32))


def _unit(x: F64 | F32) -> F32:
    peak = float(np.max(x, initial=0.0))
    return (
        np.asarray(x, dtype=np.float64) / peak if peak > 0 else np.zeros_like(x, dtype=np.float64)
    ).astype(np.float32)


def analyze(
    mono: F32,
    sr: int,
    *,
    progress: Progress | None = None,
    spec_sink: Callable[[int, F32], None] | None = None,
) -> Features:
    """Every feature of a mono track at its native rate."""
    report = progress or (lambda _stage, _f: None)
    acc = _Accumulator()
    report("spectrum", 0.05)
    _spectral_pass(mono, sr, acc, spec_sink)
    report("frames", 0.45)
    _time_pass(mono, acc)
    mel_db = librosa.power_to_db(np.concatenate(acc.mel, axis=1))
    onset_env = librosa.onset.onset_strength(S=mel_db, sr=sr, hop_length=HOP)
    n = onset_env.shape[0]
    feats = Features(
        sample_rate_hz=sr,
        duration_s=len(mono) / sr,
        frame_times_s=librosa.frames_to_time(np.arange(n), sr=sr, hop_length=HOP),
        rms=np.concatenate(acc.rms)[:n],
        spectral_centroid_hz=np.concatenate(acc.centroid)[:n],
        spectral_rolloff_hz=np.concatenate(acc.rolloff)[:n],
        zero_crossing_rate=np.concatenate(acc.zcr)[:n],
        onset_envelope=_unit(onset_env),
        bands={k: _unit(np.concatenate(v)[:n]) for k, v in acc.band_sums.items()},
    )
    report("rhythm", 0.6)
    from wow_audio.analysis.structure import rhythm, sections

    rhythm(feats, onset_env)
    report("structure", 0.85)
    mfcc = librosa.feature.mfcc(S=mel_db, n_mfcc=13)
    feats.sections_s = sections(np.concatenate(acc.chroma, axis=1), mfcc, feats)
    report("done", 1.0)
    return feats


def mono_from_file(path: Path, block_frames: int = 1 << 20) -> tuple[F32, int]:
    """Mix to mono while reading, so a long stereo file is never held whole."""
    import soundfile as sf

    parts: list[F32] = []
    with sf.SoundFile(str(path)) as fh:
        sr = int(fh.samplerate)
        for block in fh.blocks(blocksize=block_frames, dtype="float32", always_2d=True):
            parts.append(block.mean(axis=1, dtype=np.float32) if block.shape[1] > 1 else block[:, 0].copy())
    return (np.concatenate(parts) if parts else np.zeros(0, np.float32)), sr


__all__ = ["HOP", "N_FFT", "Features", "analyze", "band_envelope", "mono_from_file"]
