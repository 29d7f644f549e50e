"""Service events on wow/v1/events/{service}/{kind}: progress, results and alerts."""

from __future__ import annotations

from datetime import datetime
from enum import StrEnum
from typing import Annotated, Literal

from pydantic import AwareDatetime, Field, model_validator

from wow_proto.base import WowModel
from wow_proto.ids import ObjectId, ServiceName, Sha256Hex, VesselId


class AudioProgress(WowModel):
    type: Literal["audio-progress"] = "audio-progress"
    audio_id: Sha256Hex
    stage: str = Field(max_length=64)
    fraction: float = Field(ge=0.0, le=1.0, description="Completed fraction [1; 0–1]")


class AudioAnalyzed(WowModel):
    type: Literal["audio-analyzed"] = "audio-analyzed"
    audio_id: Sha256Hex
    ok: bool
    duration_s: float | None = Field(default=None, ge=0, description="Track length [s]")
    tempo_bpm: float | None = Field(default=None, ge=0, description="Global tempo [1/min]")
    error: str | None = None


class JobState(StrEnum):
    QUEUED = "queued"
    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"


class JobProgress(WowModel):
    type: Literal["job-progress"] = "job-progress"
    job_id: ObjectId
    state: JobState
    fraction: float = Field(ge=0.0, le=1.0, description="Completed fraction [1; 0–1]")
    message: str | None = None


class AlertFlag(StrEnum):
    OFF_PATTERN = "off-pattern"
    STALE_CLOCK = "stale-clock"
    STALE_TELEMETRY = "stale-telemetry"
    OFFLINE = "offline"
    LOW_BATTERY = "low-battery"
    GEOFENCE = "geofence"


class Alert(WowModel):
    type: Literal["alert"] = "alert"
    vessel_id: VesselId
    flag: AlertFlag
    active: bool = Field(description="True when raised, false when cleared")
    value: float | None = Field(default=None, description="Measured value, in the flag's unit [–]")
    threshold: float | None = Field(default=None, description="Threshold crossed, in the flag's unit [–]")
    message: str = Field(max_length=500)


class ShowStored(WowModel):
    type: Literal["show-stored"] = "show-stored"
    show_id: ObjectId
    content_hash: Sha256Hex
    project_id: ObjectId | None = None


class CommandAudited(WowModel):
    type: Literal["command-audited"] = "command-audited"
    command_kind: str = Field(max_length=32)
    target: str = Field(max_length=64)
    issuer: str = Field(max_length=64)
    result: str = Field(max_length=32)


EventData = Annotated[
    AudioProgress | AudioAnalyzed | JobProgress | Alert | ShowStored | CommandAudited,
    Field(discriminator="type"),
]


class Event(WowModel):
    """A service event. `kind` is the last topic level and equals `data.type`."""

    event_id: ObjectId
    service: ServiceName
    kind: str = Field(pattern=r"^[a-z][a-z0-9-]{0,47}$")
    at_utc: AwareDatetime
    data: EventData

    @model_validator(mode="after")
    def _kind_matches(self) -> Event:
        if self.kind != self.data.type:
            raise ValueError(f"kind {self.kind!r} does not match data.type {self.data.type!r}")
        return self

    @classmethod
    def of(cls, service: str, event_id: str, at_utc: datetime, data: EventData) -> Event:
        return cls(event_id=event_id, service=service, kind=data.type, at_utc=at_utc, data=data)
