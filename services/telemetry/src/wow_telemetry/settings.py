"""Settings of the telemetry service; environment prefix WOW_TELEMETRY_."""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field
from pydantic_settings import SettingsConfigDict
from wow_kit.settings import ServiceSettings


class TelemetrySettings(ServiceSettings):
    model_config = SettingsConfigDict(env_prefix="WOW_TELEMETRY_", extra="ignore", frozen=True)
    service_name: ClassVar[str] = "telemetry"
    port: int = 8704
    max_body_mb: int = Field(
        default=1, gt=0, description="Largest request body accepted [MB]; it takes only the active show's id"
    )
    showstore_url: str = Field(default="http://127.0.0.1:8703", description="Show store, for the active show")
    history: int = Field(
        default=600, ge=1, le=100_000, description="Samples kept per vessel (60 s at 10 Hz) [1]"
    )
    off_pattern_m: float = Field(default=0.5, gt=0, description="Off-pattern deviation threshold [m]")
    off_pattern_s: float = Field(default=2.0, ge=0, description="How long the deviation must last [s]")
