"""The feature pipeline, as the choreographers specified it: one STFT (Hann 2048, hop 512) feeds everything.

The plain way calls each librosa feature on the signal, and each recomputes its own STFT or framing. Here the
STFT is computed once, chunk by chunk over frames, and every per-frame feature is taken from each chunk while
it is in memory; only small per-frame results are kept. The frames are exactly librosa's (centred,
zero-padded), so every result equals the plain pipeline's, and a 30-minute track never holds its whole
spectrogram in RAM.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import librosa
import numpy as np
import numpy.typing as npt
import scipy.fft
from wow_proto.clips import BANDS_HZ

from wow_audio.analysis.bands import band_envelope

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
    beats_per_bar: npt.NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    """The bar length each beat belongs to [beats]."""
    beat_confidence: F64 = field(default_factory=lambda: np.zeros(0))
    """How sure the tracker is of each beat and its bar position [1; 0–1]."""
    rhythm_steady: bool = True
    """False when the track has no steady pulse (then there are no beats: no grid is invented)."""
    rhythm_sections: list[Any] = field(default_factory=list)
    """wow_audio.rhythm.Section per stretch of one tempo and meter."""
    rhythm_backend: str = "wow"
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


def _frames(padded: F32, first: int, count: int) -> F32:
    seg = padded[first * HOP : (first + count - 1) * HOP + N_FFT]
    return librosa.util.frame(seg, frame_length=N_FFT, hop_length=HOP)


def spectrogram_chunks(mono: F32, chunk_frames: int = CHUNK_FRAMES):  # type: ignore[no-untyped-def]
    """Yield (first frame, |STFT| chunk of shape (1025, frames)) equal to librosa.stft(mono, center=True)."""
    padded = np.pad(mono, N_FFT // 2, mode="constant")
    window = librosa.filters.get_window("hann", N_FFT, fftbins=True).astype(np.float32)[:, None]
    total = n_frames(len(mono))
    for first in range(0, total, chunk_frames):
        count = min(chunk_frames, total - first)
        spec = scipy.fft.rfft(_frames(padded, first, count) * window, axis=0, workers=-1)
        yield first, np.abs(spec).astype(np.float32, copy=False)


def _normalise_columns(x: F32, scale: F32) -> F32:
    """x / scale per column, leaving columns whose scale is below the smallest float as they are (librosa's
    `normalize` rule)."""
    tiny = np.finfo(np.float32).tiny
    return np.asarray(x / np.where(scale < tiny, np.float32(1.0), scale)[None, :], dtype=np.float32)


def _spectral_pass(
    mono: F32, sr: int, acc: _Accumulator, spec_sink: Callable[[int, F32], None] | None
) -> None:
    freqs = librosa.fft_frequencies(sr=sr, n_fft=N_FFT)
    freqs32 = freqs.astype(np.float32)
    mel_basis = librosa.filters.mel(sr=sr, n_fft=N_FFT).astype(np.float32)
    chroma_basis = librosa.filters.chroma(sr=sr, n_fft=N_FFT, tuning=0.0).astype(np.float32)
    names = list(BANDS_HZ)
    band_matrix = np.stack([(freqs >= lo) & (freqs < hi) for lo, hi in BANDS_HZ.values()]).astype(np.float32)
    for first, mag in spectrogram_chunks(mono):
        power = mag * mag
        acc.mel.append(mel_basis @ power)
        chroma = chroma_basis @ power
        acc.chroma.append(_normalise_columns(chroma, chroma.max(axis=0)))
        total = mag.sum(axis=0)
        # Centroid and 85 % rolloff straight from their definitions, as librosa computes them.
        acc.centroid.append((freqs32 @ _normalise_columns(mag, total)).astype(np.float32))
        cumulative = np.cumsum(
            np.ascontiguousarray(mag.T), axis=1
        )  # frame-major: the sum runs in memory order
        acc.rolloff.append(freqs32[np.argmax(cumulative >= 0.85 * cumulative[:, -1:], axis=1)])
        sums = band_matrix @ mag
        for i, name in enumerate(names):
            acc.band_sums[name].append(sums[i].astype(np.float64))
        if spec_sink is not None:
            spec_sink(first, mag)


TIME_CHUNK = HOP * 2048
"""Samples per chunk of the time-domain pass (a multiple of the hop, so chunks split on block edges)."""


def _frame_sums(blocks: F64, n: int) -> F64:
    """Frame sums from hop-block sums of the unpadded signal: centring pads 1024 samples, two blocks, in
    front, and every 2048-sample frame spans four blocks."""
    b = np.zeros(n + 3)
    b[2 : 2 + min(len(blocks), n + 1)] = blocks[: n + 1]
    return np.asarray(b[:n] + b[1 : n + 1] + b[2 : n + 2] + b[3 : n + 3], dtype=np.float64)


def _time_pass(mono: F32, acc: _Accumulator) -> None:
    """RMS and zero-crossing rate per frame from hop-block sums, a chunk at a time: O(samples), and no copy
    of the whole signal.

    Frames are librosa's: centred, zero-padded for RMS and edge-padded for the zero-crossing rate, which
    treats |x| ≤ 1e-10 as zero and zero as positive and counts no crossing at a frame's first sample. Edge
    padding repeats the end samples, so it adds no crossings.
    """
    n = n_frames(len(mono))
    energy: list[F64] = []
    flip_blocks: list[F64] = []
    flips_at_starts = np.zeros(n)
    previous: np.bool_ | None = None
    for start in range(0, len(mono), TIME_CHUNK):
        chunk = mono[start : start + TIME_CHUNK].astype(np.float64)
        energy.append(_blocks(chunk * chunk))
        negative = np.signbit(np.where(np.abs(chunk) <= 1e-10, 0.0, chunk))
        flips = np.empty(len(chunk), dtype=np.float64)
        flips[0] = 0.0 if previous is None else float(negative[0] != previous)
        flips[1:] = negative[1:] != negative[:-1]
        previous = negative[-1]
        flip_blocks.append(_blocks(flips))
        # A frame starting at padded index f·hop starts at signal index f·hop − 1024.
        frames = np.arange(n)
        idx = frames * HOP - N_FFT // 2 - start
        inside = (idx >= 0) & (idx < len(chunk))
        flips_at_starts[inside] = flips[idx[inside]]
    rms_sum = _frame_sums(np.concatenate(energy), n)
    acc.rms.append(np.sqrt(np.maximum(rms_sum, 0.0) / N_FFT).astype(np.float32))
    count = _frame_sums(np.concatenate(flip_blocks), n) - flips_at_starts
    acc.zcr.append((count / N_FFT).astype(np.float32))


def _blocks(x: F64) -> F64:
    full = len(x) // HOP * HOP
    head = x[:full].reshape(-1, HOP).sum(axis=1)
    return np.concatenate([head, [x[full:].sum()]]) if full < len(x) else head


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
    backend: str = "wow",
) -> Features:
    """Every feature of a mono track at its native rate (a process's first under numba's cache lock)."""
    from wow_audio.kernels import first_use

    with first_use():
        return _analyze(mono, sr, progress=progress, spec_sink=spec_sink, backend=backend)


BESIDE_FROM_CORES = 2
"""The rhythm backend runs beside the spectral pass only with more usable cores than this [1]."""


def _cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _analyze(
    mono: F32,
    sr: int,
    *,
    progress: Progress | None,
    spec_sink: Callable[[int, F32], None] | None,
    backend: str,
) -> Features:
    from wow_audio.analysis.structure import rhythm, sections
    from wow_audio.rhythm.backends import get_backend

    report = progress or (lambda _stage, _f: None)
    acc = _Accumulator()
    chosen = get_backend(backend)
    # The rhythm backend needs only the signal, so on a machine with cores to spare it runs beside the
    # spectral pass (both spend their time in numpy, scipy and numba, which release the GIL). On two cores
    # it does not: each pass's FFTs and matrix products already use both, and overlapping them made the
    # analysis slower (1.06–1.09 s against 0.93 s for 8 tracks, bench.rhythm's timing set).
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="rhythm") as pool:
        pending = pool.submit(chosen.run, mono, sr) if _cores() > BESIDE_FROM_CORES else None
        report("spectrum", 0.05)
        _spectral_pass(mono, sr, acc, spec_sink)
        report("frames", 0.45)
        _time_pass(mono, acc)
        rhythm_result = pending.result() if pending is not None else chosen.run(mono, sr)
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
    rhythm(feats, onset_env, rhythm_result, chosen.name)
    report("structure", 0.85)
    mfcc = librosa.feature.mfcc(S=mel_db, n_mfcc=13)
    feats.sections_s = sections(np.concatenate(acc.chroma, axis=1), mfcc, feats)
    report("done", 1.0)
    return feats


def mono_from_file(path: Path, block_frames: int = 1 << 20) -> tuple[F32, int]:
    """Mix to mono while reading into one preallocated buffer, so a long stereo file is never held whole."""
    import soundfile as sf

    with sf.SoundFile(str(path)) as fh:
        sr = int(fh.samplerate)
        out = np.empty(max(int(fh.frames), 0), dtype=np.float32)
        filled = 0
        for block in fh.blocks(blocksize=block_frames, dtype="float32", always_2d=True):
            mixed = block.mean(axis=1, dtype=np.float32) if block.shape[1] > 1 else block[:, 0]
            if filled + len(mixed) > len(out):  # compressed formats may only estimate their length
                out = np.concatenate([out[:filled], np.empty(len(mixed) + len(out) // 4, np.float32)])
            out[filled : filled + len(mixed)] = mixed
            filled += len(mixed)
    return out[:filled], sr


__all__ = ["HOP", "N_FFT", "Features", "analyze", "band_envelope", "mono_from_file"]
