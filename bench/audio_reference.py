"""The reference audio analysis: librosa used as its documentation suggests, everything from one spectrogram.

One STFT magnitude `S` (n_fft 2048, hop 512) feeds the spectral features, the bands, chroma and, through one
mel spectrogram, the onset envelope and the MFCCs; the one onset envelope is passed to `beat_track` and
`onset_detect` (`onset_envelope=`), as librosa's docs show for reusing it. RMS and the zero-crossing rate
are taken on the signal, which is what ours matches (`rms(S=)` would be the windowed variant).

What it leaves out against ours: the rhythm tracker (ours runs a beat/downbeat network, a tempo HMM and a
meter decoder; this is `beat_track`'s dynamic programme with a 4/4 assumption), and the stored band
spectrogram. Chroma uses tuning 0 in both, because estimating tuning needs the whole spectrogram at once.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import librosa
import numpy as np
from wow_proto.clips import BANDS_HZ

HOP, N_FFT = 512, 2048


def reference_analyze(path: Path) -> dict[str, Any]:
    y, sr = librosa.load(str(path), sr=None, mono=True)
    mag = np.abs(librosa.stft(y, n_fft=N_FFT, hop_length=HOP))
    power = mag**2
    mel_db = librosa.power_to_db(librosa.feature.melspectrogram(S=power, sr=sr))
    onset_env = librosa.onset.onset_strength(S=mel_db, sr=sr)
    tempo, beats = librosa.beat.beat_track(onset_envelope=onset_env, sr=sr, hop_length=HOP)
    onsets = librosa.onset.onset_detect(onset_envelope=onset_env, sr=sr, hop_length=HOP)
    rms = librosa.feature.rms(y=y, frame_length=N_FFT, hop_length=HOP)[0]
    centroid = librosa.feature.spectral_centroid(S=mag, sr=sr, hop_length=HOP)[0]
    rolloff = librosa.feature.spectral_rolloff(S=mag, sr=sr, hop_length=HOP, roll_percent=0.85)[0]
    zcr = librosa.feature.zero_crossing_rate(y, frame_length=N_FFT, hop_length=HOP)[0]
    freqs = librosa.fft_frequencies(sr=sr, n_fft=N_FFT)
    bands = {}
    for name, (lo, hi) in BANDS_HZ.items():
        env = mag[(freqs >= lo) & (freqs < hi)].sum(axis=0)
        bands[name] = env / env.max() if env.max() > 0 else env
    chroma = librosa.feature.chroma_stft(S=power, sr=sr, tuning=0.0)
    mfcc = librosa.feature.mfcc(S=mel_db, n_mfcc=13)
    sections = reference_sections(chroma, mfcc, beats, len(y) / sr, sr)
    return {
        "tempo_bpm": float(np.atleast_1d(tempo)[0]),
        "beats_s": librosa.frames_to_time(beats, sr=sr, hop_length=HOP),
        "onsets_s": librosa.frames_to_time(onsets, sr=sr, hop_length=HOP),
        "onset_envelope": onset_env / onset_env.max(),
        "rms": rms,
        "spectral_centroid_hz": centroid,
        "spectral_rolloff_hz": rolloff,
        "zero_crossing_rate": zcr,
        "bands": bands,
        "sections_s": sections,
    }


SECTION_SPAN_S = 20.0
"""About one section per this many seconds, between 2 and 12 sections."""


def reference_sections(
    chroma: np.ndarray, mfcc: np.ndarray, beat_frames: np.ndarray, duration_s: float, sr: int
) -> np.ndarray:
    """Section starts [s]: librosa's agglomerative segmentation of beat-synchronous chroma + MFCC into a
    number of sections set by the track's length, as librosa's segmentation example does."""
    k = int(np.clip(round(duration_s / SECTION_SPAN_S), 2, 12))
    if len(beat_frames) < 2 * k:
        return np.array([0.0])
    stacked = np.vstack([librosa.util.normalize(chroma, axis=0), librosa.util.normalize(mfcc, axis=1)])
    synced = librosa.util.sync(stacked, np.asarray(beat_frames).tolist(), aggregate=np.mean)
    bounds = librosa.segment.agglomerative(synced, k)
    return np.unique(librosa.frames_to_time(np.r_[0, beat_frames][bounds], sr=sr, hop_length=HOP))
