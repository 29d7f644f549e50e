"""Settings of the telemetry service; environment prefix WOW_TELEMETRY_."""

from __future__ import annotations

from typing import ClassVar

from pydantic_settings import SettingsConfigDict
from wow_kit.settings import ServiceSettings


class TelemetrySettings(ServiceSettings):
    model_config = SettingsConfigDict(env_prefix="WOW_TELEMETRY_", extra="ignore", frozen=True)
    service_name: ClassVar[str] = "telemetry"
    port: int = 8704
