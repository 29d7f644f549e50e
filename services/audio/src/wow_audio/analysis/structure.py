"""Rhythm and structure: tempo, beats, bars (from the rhythm backend), onsets, energy peaks and sections."""

from __future__ import annotations

import librosa
import numpy as np
import numpy.typing as npt
from scipy.signal import find_peaks

from wow_audio.analysis.pipeline import HOP, Features
from wow_audio.rhythm import RhythmResult

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
SECTION_KERNEL_S = 8.0
"""How far each side of a unit the novelty looks, and so the shortest section it starts [s]."""
NOVELTY_MIN = 0.16
"""The novelty a section boundary needs: within-minus-across similarity, of at most 2 [1]."""
MIN_SECTION_BEATS = 16
"""Fewer beats than this and sections are found on a fixed grid instead [1]."""
UNGRIDDED_UNIT_S = 0.5
"""The grid for a track without enough beats [s]."""


def rhythm(feats: Features, onset_env: F32, r: RhythmResult, backend_name: str) -> None:
    """Fill tempo, beats, bars, meter (from the backend's result), onsets and energy peaks (in place)."""
    sr = feats.sample_rate_hz
    feats.tempo_bpm = r.tempo_bpm
    feats.beats_s = r.beats_s
    feats.beat_positions = r.beat_positions
    feats.beats_per_bar = r.beats_per_bar
    feats.beat_confidence = r.confidence
    feats.downbeats_s = r.downbeats_s
    feats.rhythm_steady = r.steady
    feats.rhythm_sections = r.sections
    feats.rhythm_backend = backend_name
    onset_frames = librosa.onset.onset_detect(onset_envelope=onset_env, sr=sr, hop_length=HOP)
    feats.onsets_s = librosa.frames_to_time(onset_frames, sr=sr, hop_length=HOP)
    env = feats.onset_envelope
    feats.onset_strength = env[onset_frames].astype(np.float64)
    rms = feats.rms.astype(np.float64)
    peaks, _ = find_peaks(rms, height=0.5 * rms.max(initial=0.0), distance=max(1, round(feats.frame_rate_hz)))
    feats.energy_peaks_s = feats.frame_times_s[peaks]


def sections(chroma: F32, mfcc: F32, feats: Features) -> F64:
    """Section starts [s; track time], always beginning with 0: where the music's timbre and harmony change.

    Foote's novelty on a self-similarity matrix of beat-synchronous chroma + MFCC (on a half-second grid
    where the track has no steady beat). A boundary needs a novelty peak of at least `NOVELTY_MIN`, so a
    track without structure (a loop, a drone) is one section instead of a fixed number of arbitrary ones;
    boundaries are at least a kernel half apart and from either end, so no section is shorter than about
    `SECTION_KERNEL_S`.
    """
    units, unit_s = _units(feats)
    units = units[(units > 0) & (units < chroma.shape[1])]
    half = int(np.clip(round(SECTION_KERNEL_S / unit_s), 4, 64))
    stacked = np.vstack([librosa.util.normalize(chroma, axis=0), librosa.util.normalize(mfcc, axis=1)])
    # Whole units only: the part before the first beat and after the last is not one.
    synced = librosa.util.sync(stacked, units.tolist(), aggregate=np.mean)[:, 1:-1]
    if synced.shape[1] < 4 * half:
        return np.array([0.0])
    starts = units[boundary_units(synced, half)] / feats.frame_rate_hz
    return np.concatenate([[0.0], starts]).astype(np.float64)


def boundary_units(features: F32 | F64, half: int) -> npt.NDArray[np.intp]:
    """Indices of the units (columns of features (d, n)) that start a new section: novelty peaks of at least
    `NOVELTY_MIN`, at least `half` units apart and from either end."""
    if features.shape[1] < 2 * half:
        return np.zeros(0, dtype=np.intp)
    peaks, _ = find_peaks(novelty(_standardise(features), half), height=NOVELTY_MIN, distance=half)
    return np.asarray(peaks, dtype=np.intp)


def _units(feats: Features) -> tuple[npt.NDArray[np.int64], float]:
    """Frame indices of the units sections are built from, and a unit's length [s]: the beats, or a
    half-second grid for a track with too few of them to describe."""
    beats = np.asarray(feats.beats_s, dtype=np.float64)
    if len(beats) >= MIN_SECTION_BEATS:
        unit_s = float(np.median(np.diff(beats)))
        return np.round(beats * feats.frame_rate_hz).astype(np.int64), unit_s
    grid = np.arange(0.0, feats.duration_s, UNGRIDDED_UNIT_S)
    return np.round(grid * feats.frame_rate_hz).astype(np.int64), UNGRIDDED_UNIT_S


def _standardise(x: F32 | F64) -> F64:
    """Each feature to zero mean and unit variance over the track, so the similarity measures change, not
    the level every unit shares."""
    x = np.asarray(x, dtype=np.float64)
    return np.asarray(
        (x - x.mean(axis=1, keepdims=True)) / np.maximum(x.std(axis=1, keepdims=True), 1e-6), dtype=np.float64
    )


def novelty(features: F64, half: int) -> F64:
    """Foote's novelty of unit features (d, n): at each unit, the mean cosine similarity within the `half`
    units before it and within the `half` after, less that across the two, Gaussian-weighted; in [-2, 2].
    Zero within `half` units of either end, where the kernel does not fit."""
    unit = features / np.maximum(np.linalg.norm(features, axis=0, keepdims=True), 1e-12)
    similarity = unit.T @ unit
    # A unit's likeness to itself says nothing of change, and on a short kernel it would be most of the
    # "within" weight: noise alone would reach the threshold.
    np.fill_diagonal(similarity, 0.0)
    n = similarity.shape[0]
    out = np.zeros(n)
    if n < 2 * half:
        return out
    windows = np.lib.stride_tricks.sliding_window_view(similarity, (2 * half, 2 * half))
    # windows[i, i] is the square of the matrix whose centre is unit i + half.
    out[half : n - half + 1] = np.einsum("iijk,jk->i", windows, _checkerboard(half))
    return out


def _checkerboard(half: int) -> F64:
    """The kernel: +1 on the two diagonal quarters, -1 on the others, under a Gaussian taper, scaled so that
    its product with a similarity matrix is the weighted mean within less the weighted mean across."""
    taper = np.exp(-0.5 * ((np.arange(-half, half) + 0.5) / (half / 2)) ** 2)
    weight = np.outer(taper, taper)
    sign = np.ones((2 * half, 2 * half))
    sign[:half, half:] = sign[half:, :half] = -1.0
    return np.asarray(weight * sign / weight.sum() * 2.0, dtype=np.float64)
