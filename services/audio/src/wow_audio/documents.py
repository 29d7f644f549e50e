"""The analysis results as proto documents: what the REST API serves and what the show compiler reads."""

from __future__ import annotations

from typing import Literal

import numpy as np
from wow_proto.audio import AudioAnalysis, BeatGrid, FeatureSet, OnsetList, RhythmSection, SectionList
from wow_proto.show_codec import pack

from wow_audio import results
from wow_audio.analysis.pipeline import Features
from wow_audio.rhythm.backends import BACKENDS


def feature_set(feats: Features, fmt: Literal["json", "f32"] = "json") -> FeatureSet:
    series = {name: np.asarray(getattr(feats, name)) for name in results.SERIES}
    series |= {f"band_{k}": v for k, v in feats.bands.items()}
    base = {"frame_rate_hz": feats.frame_rate_hz, "n_frames": len(feats.frame_times_s), "format": fmt}
    if fmt == "f32":
        return FeatureSet(**base, packed={k: pack(v, "<f4") for k, v in series.items()})
    return FeatureSet(**base, arrays={k: v.astype(float).round(6).tolist() for k, v in series.items()})


def rhythm_sections(f: Features) -> list[RhythmSection]:
    return [
        RhythmSection(
            start_s=max(s.start_s, 0.0),
            end_s=max(s.end_s, 0.0),
            tempo_bpm=max(s.tempo_bpm, 0.0),
            beats_per_bar=s.beats_per_bar,
            confidence=round(s.confidence, 4),
            subdivision=3 if s.subdivision == 3 else 2,
        )
        for s in f.rhythm_sections
    ]


def beat_grid(f: Features) -> BeatGrid:
    backend = BACKENDS.get(f.rhythm_backend)
    return BeatGrid(
        tempo_bpm=f.tempo_bpm,
        beats_s=f.beats_s.tolist(),
        beat_positions=f.beat_positions.tolist(),
        downbeats_s=f.downbeats_s.tolist(),
        beats_per_bar=f.beats_per_bar.tolist(),
        steady=f.rhythm_steady,
        sections=rhythm_sections(f),
        backend=f.rhythm_backend,
        licence=backend.licence if backend else "",
    )


def onset_list(f: Features) -> OnsetList:
    return OnsetList(onsets_s=f.onsets_s.tolist(), onset_strength=f.onset_strength.tolist())


def section_list(f: Features) -> SectionList:
    return SectionList(sections_s=f.sections_s.tolist(), energy_peaks_s=f.energy_peaks_s.tolist())


def analysis(audio_id: str, f: Features) -> AudioAnalysis:
    """Everything the compiler needs in one document; features packed as float32."""
    return AudioAnalysis(
        audio_id=audio_id,
        duration_s=f.duration_s,
        beats=beat_grid(f),
        onsets=onset_list(f),
        sections=section_list(f),
        features=feature_set(f, "f32"),
    )
