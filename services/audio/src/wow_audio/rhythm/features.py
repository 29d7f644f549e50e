"""Rhythm features at 100 frames per second: onset activations (all bands and the bass) and chroma.

The beat tracker wants a finer, fixed frame rate than the rest of the analysis (hop 512 at the native rate
is 11.6 ms at 44.1 kHz but 23 ms at 22.05 kHz), so the mono signal is resampled once to 24 kHz, where a
hop of 240 samples is exactly 10 ms. The onset activation is a SuperFlux-style spectral flux: log-compressed
semitone bands, a maximum filter across frequency before the difference (vibrato and tremolo of strings and
voices do not read as onsets), half-wave rectified and summed.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import librosa
import numpy as np
import numpy.typing as npt
import scipy.fft
import scipy.ndimage

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
SR_HZ = 24000
HOP = 240
FPS = SR_HZ / HOP
"""Rhythm frames per second [Hz]."""
N_FFT = 2048
BASS_HZ = 180.0


@dataclass(frozen=True)
class RhythmFeatures:
    """Frame-rate features of one track (10 ms frames, frame k centred on k·10 ms [s; track time])."""

    activation: F64
    """Onset activation, all bands, scaled to its 99th percentile (1) [1]."""
    bass: F64
    """Onset activation below BASS_HZ, scaled the same way [1]."""
    chroma: F32
    """12 × frames, each column unit-max [1]."""
    bass_chroma: F32
    """12 × frames: pitch classes of the bass register only [1]."""
    loudness: F64
    """Frame energy [dB]."""
    duration_s: float
    log_bands: F32 | None = None
    """Log semitone bands × frames (the network's input) [1]."""

    @property
    def n_frames(self) -> int:
        return len(self.activation)


@functools.cache
def _semitone_filterbank(sr: int, n_fft: int, fmin: float = 27.5, fmax: float = 10000.0) -> F32:
    """Triangular filters one semitone apart, as a log-frequency spectrogram wants (each row unit-sum)."""
    freqs = librosa.fft_frequencies(sr=sr, n_fft=n_fft)
    n = int(np.floor(12 * np.log2(fmax / fmin)))
    centres = fmin * 2.0 ** (np.arange(-1, n + 1) / 12.0)
    bank = np.zeros((n, len(freqs)), dtype=np.float32)
    for i in range(n):
        lo, mid, hi = centres[i], centres[i + 1], centres[i + 2]
        up = (freqs - lo) / (mid - lo)
        down = (hi - freqs) / (hi - mid)
        bank[i] = np.maximum(0.0, np.minimum(up, down))
        if bank[i].sum() == 0:  # below the FFT's resolution: take the nearest bin
            bank[i, int(np.argmin(np.abs(freqs - mid)))] = 1.0
        bank[i] /= bank[i].sum()
    return bank


def _flux(log_spec: F32, lag: int = 1, width: int = 3) -> F64:
    ref = scipy.ndimage.maximum_filter1d(log_spec, size=width, axis=0)
    diff = log_spec[:, lag:] - ref[:, :-lag]
    out = np.maximum(diff, 0.0).sum(axis=0, dtype=np.float64)
    return np.concatenate([np.zeros(lag), out])


def _scale(x: F64) -> F64:
    """Scaled so its 99th percentile is 1. Not clipped: how far a beat stands above that is its accent."""
    top = float(np.percentile(x, 99)) if len(x) else 0.0
    return x / top if top > 0 else np.zeros_like(x)


@functools.cache
def _window() -> F32:
    return np.asarray(librosa.filters.get_window("hann", N_FFT, fftbins=True), dtype=np.float32)


@functools.cache
def _chroma_basis() -> F32:
    return librosa.filters.chroma(sr=SR_HZ, n_fft=N_FFT, tuning=0.0).astype(np.float32)


@functools.cache
def _n_bass_bins() -> int:
    """FFT bins below 250 Hz (the lowest ones, so a slice rather than a mask)."""
    return int(np.count_nonzero(librosa.fft_frequencies(sr=SR_HZ, n_fft=N_FFT) < 250.0))


def _unit_max(x: F32) -> F32:
    out = x / np.maximum(x.max(axis=0, keepdims=True), np.float32(1e-12))
    return np.asarray(out, dtype=np.float32)


def resample(mono: F32, sr: int) -> F32:
    """The signal at the rhythm rate (24 kHz)."""
    return np.asarray(
        librosa.resample(mono.astype(np.float32), orig_sr=sr, target_sr=SR_HZ, res_type="soxr_hq")
    )


CHUNK_FRAMES = 4096
"""Frames per STFT chunk: a 30-minute track never holds its whole spectrogram (~0.7 GB) in memory."""


def magnitude(y: F32, first: int = 0, count: int | None = None, padded: F32 | None = None) -> F32:
    """|STFT| (bins × frames) of frames first … first + count, the frames librosa.stft(center=True) makes,
    in float32 on every core. `padded` is y centred (N_FFT/2 zeros each side), when the caller has it."""
    total = 1 + len(y) // HOP
    count = total - first if count is None else min(count, total - first)
    if padded is None:
        padded = np.pad(y.astype(np.float32), N_FFT // 2, mode="constant")
    seg = padded[first * HOP : (first + count - 1) * HOP + N_FFT]
    # Frame-major, so each FFT runs over contiguous memory; the result is handed back bins × frames as a view.
    frames = librosa.util.frame(seg, frame_length=N_FFT, hop_length=HOP, axis=0)
    spec = scipy.fft.rfft(frames * _window(), axis=1, workers=-1)
    return np.asarray(np.abs(spec), dtype=np.float32).T


def log_bands(y: F32, mag: F32 | None = None) -> F32:
    """Log-compressed semitone bands (27.5 Hz – 10 kHz) × frames of a 24 kHz signal: the network's input."""
    spec = magnitude(y) if mag is None else mag
    return np.asarray(np.log1p(100.0 * (_semitone_filterbank(SR_HZ, N_FFT) @ spec)), dtype=np.float32)


def onset_activation(mono: F32, sr: int) -> F64:
    """The onset activation alone (`RhythmFeatures.activation`), for a backend that needs only it [1]."""
    return _scale(_flux(log_bands(resample(mono, sr))))


def rhythm_features(mono: F32, sr: int) -> RhythmFeatures:
    """All rhythm features of a mono track at any native rate, the spectrogram a chunk at a time."""
    y = resample(mono, sr)
    bank = _semitone_filterbank(SR_HZ, N_FFT)
    chroma_basis = _chroma_basis()
    n_bass = _n_bass_bins()
    bass_basis = np.ascontiguousarray(chroma_basis[:, :n_bass])
    parts: dict[str, list[npt.NDArray[np.generic]]] = {"log": [], "chroma": [], "bass": [], "loud": []}
    total = 1 + len(y) // HOP
    padded = np.pad(y.astype(np.float32), N_FFT // 2, mode="constant")
    for first in range(0, total, CHUNK_FRAMES):
        mag = magnitude(y, first, CHUNK_FRAMES, padded)
        power = mag * mag
        parts["log"].append(np.log1p(100.0 * (bank @ mag)).astype(np.float32))
        parts["chroma"].append(chroma_basis @ power)
        parts["bass"].append(bass_basis @ power[:n_bass])
        # float32 pairwise summation: ample for a level in dB, and no float64 copy of the spectrogram.
        parts["loud"].append(10.0 * np.log10(np.maximum(power.sum(axis=0), np.float32(1e-12))))
    log_b = np.concatenate(parts["log"], axis=1)
    freqs = 27.5 * 2.0 ** (np.arange(log_b.shape[0]) / 12.0)
    low = freqs < BASS_HZ
    return RhythmFeatures(
        activation=_scale(_flux(log_b)),
        bass=_scale(_flux(log_b[low])),
        chroma=_unit_max(np.concatenate(parts["chroma"], axis=1).astype(np.float32)),
        bass_chroma=_unit_max(np.concatenate(parts["bass"], axis=1).astype(np.float32)),
        loudness=np.concatenate(parts["loud"]).astype(np.float64),
        duration_s=len(mono) / sr,
        log_bands=log_b,
    )
