"""Audio-analysis payloads shared by the audio service, the CLI and the Studio."""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated, Literal

from pydantic import Field

from wow_proto.base import WowModel
from wow_proto.grid import MAX_BEATS_PER_BAR, MAX_TRACK_TIME_S, Subdivision
from wow_proto.ids import Sha256Hex
from wow_proto.show import PackedArray

MAX_SAMPLE_RATE_HZ = 768_000
"""The highest native sample rate a track may declare [Hz]: past every converter sold."""
MAX_ANALYSED_BPM = 1000.0
"""The fastest tempo an analysis may report [1/min]: past every tracker's range, so a client's inline
analysis cannot carry a tempo no track has."""
MAX_FEATURE_VALUE = 1.0e6
"""The largest magnitude of a per-frame feature [its unit]: spectral ones are in Hz, the rest in [0, 1]."""
TrackTime = Annotated[float, Field(ge=-MAX_TRACK_TIME_S, le=MAX_TRACK_TIME_S)]
"""[s; track time]"""
Unit = Annotated[float, Field(ge=0, le=1)]
"""[1; 0–1]"""
BarPosition = Annotated[int, Field(ge=1, le=MAX_BEATS_PER_BAR)]
BarLength = Annotated[int, Field(ge=1, le=MAX_BEATS_PER_BAR)]
Feature = Annotated[float, Field(ge=-MAX_FEATURE_VALUE, le=MAX_FEATURE_VALUE)]


class AnalyzeSummary(WowModel):
    """What `wow analyze FILE --json` prints: one object on stdout."""

    duration_s: float = Field(ge=0, description="Track length [s]")
    sample_rate_hz: int = Field(gt=0, le=MAX_SAMPLE_RATE_HZ, description="Native sample rate [Hz]")
    tempo_bpm: float = Field(ge=0, description="Global tempo [1/min]")
    beats_s: list[float] = Field(description="Tracked beat times [s; track time]")
    downbeats_s: list[float] = Field(description="First beat of each bar [s; track time]")
    onsets_s: list[float] = Field(description="Detected onset times [s; track time]")
    onset_strength: list[float] = Field(description="Strength of each onset, normalised [1; 0–1]")
    sections_s: list[float] = Field(description="Section start times [s; track time]")
    elapsed_s: float = Field(ge=0, description="Analysis wall time [s]")
    beats_per_bar: int = Field(
        default=4, ge=0, le=32, description="Most common bar length; 0 = no pulse [beats]"
    )
    steady: bool = Field(default=True, description="False when no steady pulse was found")
    rhythm_sections: list[RhythmSection] = Field(default_factory=list, description="Tempo, meter, confidence")
    backend: str = Field(default="wow", max_length=32, description="Rhythm tracker used")
    licence: str = Field(default="", max_length=200, description="The tracker's licence")


class AudioStatus(StrEnum):
    PENDING = "pending"
    ANALYZING = "analyzing"
    READY = "ready"
    FAILED = "failed"


class AudioInfo(WowModel):
    """An uploaded track: content-addressed by the sha256 of its bytes."""

    audio_id: Sha256Hex
    filename: str = Field(max_length=255)
    format: str = Field(
        max_length=16, description="Container as stored: WAV, FLAC, OGG or MP3 (AIFF and M4A kept as FLAC)"
    )
    sample_rate_hz: int = Field(gt=0, le=MAX_SAMPLE_RATE_HZ, description="Native sample rate [Hz]")
    channels: int = Field(gt=0, description="Channel count [1]")
    duration_s: float = Field(gt=0, description="Track length [s]")
    size_bytes: int = Field(gt=0, description="File size [bytes]")
    status: AudioStatus
    progress: float = Field(default=0.0, ge=0, le=1, description="Analysis progress [1; 0–1]")
    error: str | None = None
    tempo_bpm: float | None = Field(default=None, ge=0, description="Global tempo once analysed [1/min]")


class RhythmSection(WowModel):
    """A stretch of the track with one tempo and meter, and how sure the analysis is of it."""

    start_s: float = Field(ge=0, le=MAX_TRACK_TIME_S, description="Section start [s; track time]")
    end_s: float = Field(ge=0, le=MAX_TRACK_TIME_S, description="Section end [s; track time]")
    tempo_bpm: float = Field(
        ge=0, le=MAX_ANALYSED_BPM, description="Median beat tempo in the section; 0 = no pulse [1/min]"
    )
    beats_per_bar: int = Field(ge=0, le=32, description="Bar length; 0 = no pulse [beats]")
    confidence: float = Field(ge=0, le=1, description="How clearly beats and bars were heard [1; 0–1]")
    subdivision: Subdivision = Field(
        default=2,
        description="Tatums in each beat: 3 where the beats divide in three (6/8, 9/8, 12/8 or a shuffle), "
        "else 2; 2 also where the tracker does not tell [1]",
    )


class BeatGrid(WowModel):
    tempo_bpm: float = Field(
        ge=0, le=MAX_ANALYSED_BPM, description="Global tempo; 0 = no steady pulse [1/min]"
    )
    beats_s: list[TrackTime] = Field(description="Beat times [s; track time]")
    beat_positions: list[BarPosition] = Field(
        description="Position of each beat in its bar, 1 = downbeat [1]"
    )
    downbeats_s: list[TrackTime] = Field(description="Downbeat times [s; track time]")
    beats_per_bar: list[BarLength] = Field(
        default_factory=list, description="Bar length each beat belongs to [beats]; empty for old analyses"
    )
    steady: bool = Field(
        default=True, description="False when the track has no steady pulse: then no grid is invented"
    )
    sections: list[RhythmSection] = Field(default_factory=list, description="Tempo, meter and confidence")
    backend: str = Field(default="wow", max_length=32, description="The rhythm tracker that made this grid")
    licence: str = Field(default="", max_length=200, description="Licence of that tracker (and its model)")


class OnsetList(WowModel):
    onsets_s: list[TrackTime] = Field(description="Onset times [s; track time]")
    onset_strength: list[Unit] = Field(description="Normalised strength per onset [1; 0–1]")


class SectionList(WowModel):
    sections_s: list[TrackTime] = Field(description="Section start times [s; track time]")
    energy_peaks_s: list[TrackTime] = Field(description="Global RMS energy peaks [s; track time]")


class WaveformLevel(WowModel):
    """Min/max of the mono signal per bucket: what the Studio draws without decoding audio."""

    level: int = Field(ge=0, description="Zoom level, 0 = finest [1]")
    levels: int = Field(gt=0, description="Number of levels available [1]")
    samples_per_bucket: int = Field(gt=0, description="Audio samples per bucket [1]")
    bucket_s: float = Field(gt=0, description="Bucket duration [s]")
    min: list[float] = Field(description="Bucket minima [1; full scale]")
    max: list[float] = Field(description="Bucket maxima [1; full scale]")


MAX_FRAMES = 4_000_000
"""Two hours at over 500 frames a second: more than any analysis makes [1]."""


class FeatureSet(WowModel):
    """Per-frame features. With format=f32 each array travels as a packed float32 blob instead of a list."""

    frame_rate_hz: float = Field(gt=0, le=1000, description="Feature frames per second [Hz]")
    n_frames: int = Field(ge=0, le=MAX_FRAMES, description="Frame count [1]")
    format: Literal["json", "f32"]
    arrays: dict[str, list[Feature]] = Field(
        default_factory=dict,
        description="frame_times_s [s], rms [1], spectral_centroid_hz [Hz], spectral_rolloff_hz [Hz], "
        "zero_crossing_rate [1], onset_envelope [1] and one unit-peak envelope per band [1]",
    )
    packed: dict[str, PackedArray] = Field(default_factory=dict, description="The same arrays as float32 [–]")


class BandResult(WowModel):
    band: str = Field(max_length=32)
    lo_hz: float = Field(ge=0, description="Band lower edge [Hz]")
    hi_hz: float = Field(gt=0, description="Band upper edge [Hz]")
    frame_rate_hz: float = Field(gt=0, description="Envelope frames per second [Hz]")
    peaks_s: list[float] = Field(description="Peak times [s; track time]")
    peak_heights: list[float] = Field(description="Envelope value at each peak [1; unit peak]")
    envelope: list[float] | None = Field(
        default=None, description="The unit-peak envelope, when asked for [1]"
    )


class AudioAnalysis(WowModel):
    """Everything the show compiler reads of an analysed track, in one document (track time throughout)."""

    audio_id: Sha256Hex
    duration_s: float = Field(gt=0, le=MAX_TRACK_TIME_S, description="Track length [s]")
    beats: BeatGrid
    onsets: OnsetList
    sections: SectionList
    features: FeatureSet
