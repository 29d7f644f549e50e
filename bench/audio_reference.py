"""The plain, straightforward librosa pipeline: each feature computed from the signal on its own.

This is the anchor for the audio benchmark and the ground truth ours must match (tempo, beats, features).
Chroma uses tuning 0 in both, because estimating tuning needs the whole spectrogram at once.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import librosa
import numpy as np
from wow_proto.clips import BANDS_HZ


def reference_analyze(path: Path) -> dict[str, Any]:
    y, sr = librosa.load(str(path), sr=None, mono=True)
    hop, n_fft = 512, 2048
    onset_env = librosa.onset.onset_strength(y=y, sr=sr, hop_length=hop)
    tempo, beats = librosa.beat.beat_track(y=y, sr=sr, hop_length=hop)
    onsets = librosa.onset.onset_detect(y=y, sr=sr, hop_length=hop)
    rms = librosa.feature.rms(y=y, frame_length=n_fft, hop_length=hop)[0]
    centroid = librosa.feature.spectral_centroid(y=y, sr=sr, n_fft=n_fft, hop_length=hop)[0]
    rolloff = librosa.feature.spectral_rolloff(y=y, sr=sr, n_fft=n_fft, hop_length=hop, roll_percent=0.85)[0]
    zcr = librosa.feature.zero_crossing_rate(y, frame_length=n_fft, hop_length=hop)[0]
    mag = np.abs(librosa.stft(y, n_fft=n_fft, hop_length=hop))
    freqs = librosa.fft_frequencies(sr=sr, n_fft=n_fft)
    bands = {}
    for name, (lo, hi) in BANDS_HZ.items():
        env = mag[(freqs >= lo) & (freqs < hi)].sum(axis=0)
        bands[name] = env / env.max() if env.max() > 0 else env
    chroma = librosa.feature.chroma_stft(y=y, sr=sr, n_fft=n_fft, hop_length=hop, tuning=0.0)
    mfcc = librosa.feature.mfcc(y=y, sr=sr, n_mfcc=13)
    k = int(np.clip(round(len(y) / sr / 20.0), 2, 12))
    sections = np.array([0.0])
    if len(beats) >= 2 * k:
        stacked = np.vstack([librosa.util.normalize(chroma, axis=0), librosa.util.normalize(mfcc, axis=1)])
        bounds = librosa.segment.agglomerative(librosa.util.sync(stacked, beats, aggregate=np.mean), k)
        sections = np.unique(librosa.frames_to_time(np.r_[0, beats][bounds], sr=sr, hop_length=hop))
    return {
        "tempo_bpm": float(np.atleast_1d(tempo)[0]),
        "beats_s": librosa.frames_to_time(beats, sr=sr, hop_length=hop),
        "onsets_s": librosa.frames_to_time(onsets, sr=sr, hop_length=hop),
        "onset_envelope": onset_env / onset_env.max(),
        "rms": rms,
        "spectral_centroid_hz": centroid,
        "spectral_rolloff_hz": rolloff,
        "zero_crossing_rate": zcr,
        "bands": bands,
        "sections_s": sections,
    }
