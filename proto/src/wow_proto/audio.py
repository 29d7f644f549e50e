"""Audio-analysis payloads shared by the audio service, the CLI and the Studio."""

from __future__ import annotations

from pydantic import Field

from wow_proto.base import WowModel


class AnalyzeSummary(WowModel):
    """What `wow analyze FILE --json` prints: one object on stdout."""

    duration_s: float = Field(ge=0, description="Track length [s]")
    sample_rate_hz: int = Field(gt=0, description="Native sample rate [Hz]")
    tempo_bpm: float = Field(ge=0, description="Global tempo [1/min]")
    beats_s: list[float] = Field(description="Tracked beat times [s; track time]")
    downbeats_s: list[float] = Field(description="First beat of each bar [s; track time]")
    onsets_s: list[float] = Field(description="Detected onset times [s; track time]")
    onset_strength: list[float] = Field(description="Strength of each onset, normalised [1; 0–1]")
    sections_s: list[float] = Field(description="Section start times [s; track time]")
    elapsed_s: float = Field(ge=0, description="Analysis wall time [s]")
