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
SECTION_SPAN_S = 20.0
"""About one section per this many seconds, between 2 and 12 sections."""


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
