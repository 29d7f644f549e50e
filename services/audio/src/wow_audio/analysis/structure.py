"""Rhythm and structure: tempo, beats, bars, onsets, energy peaks and sections."""

from __future__ import annotations

import librosa
import numpy as np
import numpy.typing as npt
from scipy.signal import find_peaks

from wow_audio.analysis.pipeline import HOP, Features
from wow_audio.analysis.tempo import global_tempo

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
BEATS_PER_BAR = 4
SECTION_SPAN_S = 20.0
"""About one section per this many seconds, between 2 and 12 sections."""


def rhythm(feats: Features, onset_env: F32) -> None:
    """Fill tempo, beats, bar positions, downbeats, onsets and energy peaks (in place)."""
    sr = feats.sample_rate_hz
    feats.tempo_bpm = global_tempo(onset_env, sr, HOP)
    _, beat_frames = librosa.beat.beat_track(
        onset_envelope=onset_env, sr=sr, hop_length=HOP, bpm=feats.tempo_bpm
    )
    feats.beats_s = librosa.frames_to_time(beat_frames, sr=sr, hop_length=HOP)
    phase = downbeat_phase(beat_frames, onset_env, feats.bands["bass"], feats.bands["sub_bass"])
    feats.beat_positions = ((np.arange(len(beat_frames)) - phase) % BEATS_PER_BAR + 1).astype(np.int64)
    feats.downbeats_s = feats.beats_s[feats.beat_positions == 1]
    onset_frames = librosa.onset.onset_detect(onset_envelope=onset_env, sr=sr, hop_length=HOP)
    feats.onsets_s = librosa.frames_to_time(onset_frames, sr=sr, hop_length=HOP)
    env = feats.onset_envelope
    feats.onset_strength = env[onset_frames].astype(np.float64)
    rms = feats.rms.astype(np.float64)
    peaks, _ = find_peaks(rms, height=0.5 * rms.max(initial=0.0), distance=max(1, round(feats.frame_rate_hz)))
    feats.energy_peaks_s = feats.frame_times_s[peaks]


def downbeat_phase(beat_frames: npt.NDArray[np.intp], onset_env: F32, bass: F32, sub_bass: F32) -> int:
    """Which of the first four beats starts a bar: the phase whose beats carry the most accent.

    Accent is onset strength plus low-frequency energy, both unit-normalised; in most popular music the
    kick and the bass land hardest on the downbeat.
    """
    if len(beat_frames) < BEATS_PER_BAR:
        return 0
    onset = onset_env / max(float(onset_env.max(initial=0.0)), 1e-12)
    accent = onset[beat_frames] + bass[beat_frames] + sub_bass[beat_frames]
    scores = [float(np.mean(accent[p::BEATS_PER_BAR])) for p in range(BEATS_PER_BAR)]
    return int(np.argmax(scores))


def sections(chroma: F32, mfcc: F32, feats: Features) -> F64:
    """Section starts [s]: agglomerative segmentation of beat-synchronous chroma + MFCC."""
    beats = librosa.time_to_frames(feats.beats_s, sr=feats.sample_rate_hz, hop_length=HOP)
    k = int(np.clip(round(feats.duration_s / SECTION_SPAN_S), 2, 12))
    if len(beats) < 2 * k:
        return np.array([0.0])
    stacked = np.vstack([librosa.util.normalize(chroma, axis=0), librosa.util.normalize(mfcc, axis=1)])
    synced = librosa.util.sync(stacked, beats.tolist(), aggregate=np.mean)
    bounds = librosa.segment.agglomerative(synced, k)
    edges = np.r_[0, beats][bounds]
    return np.unique(librosa.frames_to_time(edges, sr=feats.sample_rate_hz, hop_length=HOP))
