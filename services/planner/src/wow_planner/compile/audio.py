"""The analysed track as the compiler reads it: features and triggers on show time.

Track time becomes show time by adding the audio reference's offset. Features are normalised to [0, 1]
(the band envelopes and the onset envelope already are; RMS is scaled by its peak, the spectral centroid
by the Nyquist-ish 8 kHz), and read by linear interpolation at any show time.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy.signal import find_peaks
from wow_proto.audio import AudioAnalysis
from wow_proto.clips import BANDS_HZ, FeatureSource, TriggerSource
from wow_proto.grid import GridMap, grid_beats, section_tatums, tatum_times
from wow_proto.show_codec import unpack

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
CENTROID_FULL_HZ = 8000.0


class AudioFeatureError(ValueError):
    """A clip asks for an audio feature the analysis does not have."""


@dataclass(frozen=True)
class AudioContext:
    frame_t_s: F64
    """Feature frame times [s; show time]."""
    envelopes: dict[str, F64]
    """rms, onset_strength, spectral_centroid and each band name, all in [0, 1]."""
    beats_s: F64 = field(default_factory=lambda: np.zeros(0))
    """[s; show time]"""
    downbeats_s: F64 = field(default_factory=lambda: np.zeros(0))
    tatums_s: F64 = field(default_factory=lambda: np.zeros(0))
    """Every beat and the points dividing it into its tatums [s; show time]."""
    onsets_s: F64 = field(default_factory=lambda: np.zeros(0))
    sections_s: F64 = field(default_factory=lambda: np.zeros(0))
    fingerprint: str = "silence"
    """What the analysis was (its audio id and offset): part of every cache key that reads audio."""

    @classmethod
    def silence(cls) -> AudioContext:
        return cls(np.array([0.0, 1.0]), {})

    @classmethod
    def from_analysis(
        cls, a: AudioAnalysis, offset_s: float = 0.0, grid: GridMap | None = None
    ) -> AudioContext:
        """The analysis on show time; with the artist's grid, beats and downbeats come from the grid."""
        fs = a.features
        arrays = {k: np.asarray(unpack(v), dtype=np.float64) for k, v in fs.packed.items()}
        arrays |= {k: np.asarray(v, dtype=np.float64) for k, v in fs.arrays.items()}
        times = arrays.pop("frame_times_s", None)
        if times is None:
            times = np.arange(fs.n_frames) / fs.frame_rate_hz
        env: dict[str, F64] = {}
        if "rms" in arrays:
            env["rms"] = _unit_peak(arrays.pop("rms"))
        if "onset_envelope" in arrays:
            env["onset_strength"] = np.clip(arrays.pop("onset_envelope"), 0.0, 1.0)
        if "spectral_centroid_hz" in arrays:
            env["spectral_centroid"] = np.clip(
                arrays.pop("spectral_centroid_hz") / CENTROID_FULL_HZ, 0.0, 1.0
            )
        bands = {k.removeprefix("band_"): v for k, v in arrays.items()}
        env |= {k: np.clip(v, 0.0, 1.0) for k, v in bands.items() if k in BANDS_HZ}
        shift = float(offset_s)
        beats, downbeats, tatums = _beats(a, grid)
        return cls(
            frame_t_s=times + shift,
            envelopes=env,
            beats_s=beats + shift,
            downbeats_s=downbeats + shift,
            tatums_s=tatum_times(beats, tatums) + shift,
            onsets_s=np.asarray(a.onsets.onsets_s) + shift,
            sections_s=np.asarray(a.sections.sections_s) + shift,
            fingerprint=f"{a.audio_id}@{shift:.6f}" + (f"#{_grid_digest(grid)}" if grid else ""),
        )

    # ---- reading ------------------------------------------------------------------------------------
    def envelope(self, name: str, band: str | None, lo_hz: float | None, hi_hz: float | None) -> F64:
        """The named feature's frames; a band either by name or as the overlap-weighted standard bands."""
        key = band if name == "band" else name
        if name == "band" and key is None:
            return self._custom_band(lo_hz, hi_hz)
        if key not in self.envelopes:
            have = ", ".join(sorted(self.envelopes)) or "none (no audio)"
            raise AudioFeatureError(f"the analysis has no {key!r} feature; it has {have}")
        return self.envelopes[key]

    def _custom_band(self, lo_hz: float | None, hi_hz: float | None) -> F64:
        if lo_hz is None or hi_hz is None or hi_hz <= lo_hz:
            raise AudioFeatureError("a custom band needs lo_hz < hi_hz")
        weights = {
            name: max(0.0, min(hi_hz, hi) - max(lo_hz, lo)) / (hi - lo)
            for name, (lo, hi) in BANDS_HZ.items()
            if name in self.envelopes
        }
        total = sum(weights.values())
        if total <= 0:
            raise AudioFeatureError(f"no analysed band overlaps {lo_hz}–{hi_hz} Hz")
        mix = sum(w * self.envelopes[name] for name, w in weights.items())
        return _unit_peak(np.asarray(mix, dtype=np.float64))

    def feature(self, source: FeatureSource, t_s: F64) -> F64:
        """The feature in [0, 1] at show times t_s (0 outside the track)."""
        frames = self.envelope(source.feature, source.band, source.lo_hz, source.hi_hz)
        return np.interp(t_s, self.frame_t_s, frames, left=0.0, right=0.0)

    def triggers(self, source: TriggerSource) -> F64:
        """Trigger times [s; show time]."""
        match source.trigger:
            case "beats":
                return self.beats_s
            case "downbeats":
                return self.downbeats_s
            case "tatums":
                return self.tatums_s
            case "onsets":
                return self.onsets_s
            case "band_peaks":
                return self._band_peaks(source)
        raise AudioFeatureError(f"unknown trigger {source.trigger!r}")

    def _band_peaks(self, source: TriggerSource) -> F64:
        env = self.envelope("band", source.band, source.lo_hz, source.hi_hz)
        rate = (len(self.frame_t_s) - 1) / max(float(self.frame_t_s[-1] - self.frame_t_s[0]), 1e-9)
        distance = max(1, round(source.distance_s * rate)) if source.distance_s else None
        idx, _ = find_peaks(env, height=source.height, distance=distance, prominence=source.prominence)
        return np.asarray(self.frame_t_s[idx], dtype=np.float64)


def _beats(a: AudioAnalysis, grid: GridMap | None) -> tuple[F64, F64, I64]:
    """Beat and downbeat times [s; track time] and each beat's tatums: the artist's grid when there is one,
    else the analysis' (its sections say how their beats divide)."""
    if grid is None:
        beats = np.asarray(a.beats.beats_s, dtype=np.float64)
        starts = np.array([s.start_s for s in a.beats.sections], dtype=np.float64)
        tatums = section_tatums(beats, starts, [s.subdivision for s in a.beats.sections])
        return beats, np.asarray(a.beats.downbeats_s, dtype=np.float64), tatums
    made = grid_beats(grid, a.duration_s)
    beats = np.asarray(made.beats_s, dtype=np.float64)
    downs = beats[np.asarray(made.beat_positions) == 1]
    return beats, downs, np.asarray(made.tatums, dtype=np.int64)


def _grid_digest(grid: GridMap) -> str:
    return hashlib.sha256(grid.to_json_bytes()).hexdigest()[:16]


def _unit_peak(x: F64) -> F64:
    peak = float(np.max(x)) if len(x) else 0.0
    return np.asarray(x / peak if peak > 0 else x, dtype=np.float64)
