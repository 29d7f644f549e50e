"""Global tempo from a lean tempogram.

librosa's estimator averages a local autocorrelation (an 8 s window) of the onset envelope over every frame;
for a long track that tempogram alone is several GB and most of the analysis time. The average changes only
slowly from frame to frame, so here it is taken over every STRIDE-th frame, in float32, a chunk at a time, and
handed to ``librosa.feature.tempo`` as its precomputed tempogram: the same estimator, the same prior.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

import librosa
import numpy as np
import numpy.typing as npt
import scipy.fft

F32 = npt.NDArray[np.float32]
STRIDE = 4
"""Every this many frames contributes a tempogram column [1]."""
COLUMNS_PER_CHUNK = 2048
AC_SIZE_S = 8.0


def tempogram_columns(onset_env: F32, sr: int, hop: int, stride: int = STRIDE) -> Iterator[F32]:
    """librosa's tempogram columns (the windowed autocorrelation, win lags, each unit at its peak; an
    all-zero window gives zeros) at every `stride`-th frame, column j centred on frame j·stride, yielded
    COLUMNS_PER_CHUNK at a time as (columns × lags) [1]."""
    win = int(librosa.time_to_frames(AC_SIZE_S, sr=sr, hop_length=hop))
    n = onset_env.shape[-1]
    padded = np.pad(onset_env.astype(np.float32), (win // 2, win // 2), mode="linear_ramp", end_values=(0, 0))
    window = librosa.filters.get_window("hann", win, fftbins=True).astype(np.float32)
    n_fft = scipy.fft.next_fast_len(2 * win - 1, real=True)
    starts = np.arange(0, n, stride)
    for first in range(0, len(starts), COLUMNS_PER_CHUNK):
        cols = starts[first : first + COLUMNS_PER_CHUNK]
        frames = padded[cols[:, None] + np.arange(win)[None, :]] * window[None, :]
        spec = scipy.fft.rfft(frames, n=n_fft, axis=1, workers=-1)
        ac = scipy.fft.irfft(np.abs(spec) ** 2, n=n_fft, axis=1, workers=-1)[:, :win]
        peak = np.max(np.abs(ac), axis=1, keepdims=True)
        yield np.where(peak > 0, ac / np.where(peak > 0, peak, 1), 0)


def column_mean(chunks: Iterable[F32], n_lags: int) -> npt.NDArray[np.float64]:
    """The mean of tempogram columns given a chunk at a time (lags,): each chunk summed in float32, the
    chunks in float64."""
    total = np.zeros(n_lags, dtype=np.float64)
    count = 0
    for chunk in chunks:
        total += np.sum(chunk, axis=0)
        count += len(chunk)
    return total / max(count, 1)


def mean_tempogram(onset_env: F32, sr: int, hop: int, stride: int = STRIDE) -> npt.NDArray[np.float64]:
    """Mean of the per-frame, max-normalised windowed autocorrelation (win × 1), as librosa defines it."""
    win = int(librosa.time_to_frames(AC_SIZE_S, sr=sr, hop_length=hop))
    return column_mean(tempogram_columns(onset_env, sr, hop, stride), win)[:, None]


def global_tempo(onset_env: F32, sr: int, hop: int) -> float:
    tg = mean_tempogram(onset_env, sr, hop)
    return float(
        librosa.feature.tempo(onset_envelope=onset_env, sr=sr, hop_length=hop, tg=tg, aggregate=None)[0]
    )
