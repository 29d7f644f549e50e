"""Analysis results on disk: per-frame features and rhythm in one .npz, the waveform pyramid in another,
and the magnitude spectrogram (float16, bins × frames) as a raw file custom bands are summed from."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from threading import Lock

import numpy as np
import numpy.typing as npt
from wow_proto.clips import BANDS_HZ

from wow_audio.analysis.bands import band_envelope
from wow_audio.analysis.pipeline import HOP, N_FFT, Features
from wow_audio.rhythm import Section

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
N_BINS = N_FFT // 2 + 1
RHYTHM = (
    "beats_s",
    "beat_positions",
    "downbeats_s",
    "beats_per_bar",
    "beat_confidence",
    "onsets_s",
    "onset_strength",
    "sections_s",
    "energy_peaks_s",
)
SECTION_COLUMNS = 6
"""A stored rhythm section: start, end, tempo, bar length, confidence and the beats' division."""
SERIES = (
    "frame_times_s",
    "rms",
    "spectral_centroid_hz",
    "spectral_rolloff_hz",
    "zero_crossing_rate",
    "onset_envelope",
)


@dataclass
class Paths:
    root: Path

    def features(self, audio_id: str) -> Path:
        return self.root / "features" / f"{audio_id}.npz"

    def waveform(self, audio_id: str) -> Path:
        return self.root / "features" / f"{audio_id}.waveform.npz"

    def spectrogram(self, audio_id: str) -> Path:
        return self.root / "features" / f"{audio_id}.spec.f16"


class SpectrogramWriter:
    """Receives STFT magnitude chunks during analysis and appends them, frame-major float16, to a file.

    Plain writes rather than a memory map: mapped dirty pages would count against the analysis' memory.
    """

    def __init__(self, path: Path, n_samples: int) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        self.tmp = path.with_suffix(".part")
        self.path = path
        self.fh = self.tmp.open("wb")

    def __call__(self, first: int, mag: F32) -> None:
        self.fh.write(np.ascontiguousarray(mag.T, dtype=np.float16).tobytes())

    def close(self) -> None:
        self.fh.close()
        self.tmp.replace(self.path)


def save(paths: Paths, audio_id: str, feats: Features, wave: list[tuple[F32, F32]]) -> None:
    target = paths.features(audio_id)
    target.parent.mkdir(parents=True, exist_ok=True)
    arrays: dict[str, npt.NDArray[np.generic]] = {name: np.asarray(getattr(feats, name)) for name in SERIES}
    arrays |= {f"band_{k}": v for k, v in feats.bands.items()}
    arrays |= {name: np.asarray(getattr(feats, name)) for name in RHYTHM}
    arrays["scalars"] = np.array([feats.sample_rate_hz, feats.duration_s, feats.tempo_bpm])
    arrays["rhythm_steady"] = np.array(feats.rhythm_steady)
    arrays["rhythm_backend"] = np.array(feats.rhythm_backend)
    arrays["rhythm_sections"] = np.array(
        [
            [s.start_s, s.end_s, s.tempo_bpm, s.beats_per_bar, s.confidence, s.subdivision]
            for s in feats.rhythm_sections
        ],
        dtype=np.float64,
    ).reshape(-1, SECTION_COLUMNS)
    _atomic_npz(target, arrays)
    waves = {f"min_{i}": lo for i, (lo, _) in enumerate(wave)} | {
        f"max_{i}": hi for i, (_, hi) in enumerate(wave)
    }
    _atomic_npz(paths.waveform(audio_id), waves)


def _atomic_npz(path: Path, arrays: Mapping[str, npt.NDArray[np.generic]]) -> None:
    tmp = path.with_name(path.name + ".part")
    with tmp.open("wb") as fh:
        np.savez(fh, **arrays)  # type: ignore[arg-type]
    tmp.replace(path)


def load(paths: Paths, audio_id: str) -> Features:
    with np.load(paths.features(audio_id)) as z:
        sr, duration, tempo = z["scalars"]
        feats = Features(
            sample_rate_hz=int(sr),
            duration_s=float(duration),
            frame_times_s=z["frame_times_s"],
            rms=z["rms"],
            spectral_centroid_hz=z["spectral_centroid_hz"],
            spectral_rolloff_hz=z["spectral_rolloff_hz"],
            zero_crossing_rate=z["zero_crossing_rate"],
            onset_envelope=z["onset_envelope"],
            bands={k: z[f"band_{k}"] for k in BANDS_HZ},
        )
        feats.tempo_bpm = float(tempo)
        for name in RHYTHM:
            if name in z.files:  # analyses stored before a field existed keep its default
                setattr(feats, name, z[name])
        if "rhythm_steady" in z.files:
            feats.rhythm_steady = bool(z["rhythm_steady"])
            feats.rhythm_backend = str(z["rhythm_backend"])
            feats.rhythm_sections = [_section(row) for row in z["rhythm_sections"]]
    return feats


def _section(row: npt.NDArray[np.float64]) -> Section:
    """A stored section; one stored before the beats' division was told has 5 columns, and divides in two."""
    a, b, c, d, e = row[:5]
    sub = int(row[5]) if len(row) >= SECTION_COLUMNS else 2
    return Section(float(a), float(b), float(c), int(d), float(e), sub)


def load_waveform(paths: Paths, audio_id: str) -> list[tuple[F32, F32]]:
    with np.load(paths.waveform(audio_id)) as z:
        levels = len([k for k in z.files if k.startswith("min_")])
        return [(z[f"min_{i}"], z[f"max_{i}"]) for i in range(levels)]


def custom_band(paths: Paths, audio_id: str, sr: int, lo_hz: float, hi_hz: float) -> F32:
    """Unit-peak envelope of an arbitrary band, summed from the stored spectrogram."""
    path = paths.spectrogram(audio_id)
    frames = path.stat().st_size // (2 * N_BINS)
    mm = np.memmap(path, dtype=np.float16, mode="r", shape=(frames, N_BINS))
    freqs = np.fft.rfftfreq(N_FFT, 1.0 / sr)
    rows = np.flatnonzero((freqs >= lo_hz) & (freqs < hi_hz))
    if len(rows) == 0:
        return np.zeros(frames, np.float32)
    block = np.asarray(mm[:, rows[0] : rows[-1] + 1], dtype=np.float32).T
    return band_envelope(block, np.asarray(freqs[rows[0] : rows[-1] + 1], dtype=np.float64), lo_hz, hi_hz)


class FeatureCache:
    """A few recently used tracks' features in memory, so repeated queries never touch the disk."""

    def __init__(self, paths: Paths, capacity: int = 4) -> None:
        self.paths, self.capacity = paths, capacity
        self._items: OrderedDict[str, Features] = OrderedDict()
        self._lock = Lock()

    def get(self, audio_id: str) -> Features:
        with self._lock:
            if audio_id in self._items:
                self._items.move_to_end(audio_id)
                return self._items[audio_id]
        feats = load(self.paths, audio_id)
        with self._lock:
            self._items[audio_id] = feats
            while len(self._items) > self.capacity:
                self._items.popitem(last=False)
        return feats


__all__ = ["HOP", "FeatureCache", "Paths", "SpectrogramWriter", "custom_band", "load", "save"]
