"""Settings of the operator service; environment prefix WOW_OPERATOR_."""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field
from pydantic_settings import SettingsConfigDict
from wow_kit.settings import ServiceSettings


class OperatorSettings(ServiceSettings):
    model_config = SettingsConfigDict(env_prefix="WOW_OPERATOR_", extra="ignore", frozen=True)
    service_name: ClassVar[str] = "operator"
    port: int = 8705
    max_body_mb: int = Field(
        default=4, gt=0, description="Largest request body accepted [MB]; a 2000-vessel assignment is under 1"
    )
    issuer: str = Field(default="operator", max_length=64, description="Who the commands say issued them")
    showstore_url: str = Field(
        default="http://127.0.0.1:8703", description="Show store (shows, SITL reports)"
    )
    showstore_public_url: str | None = Field(
        default=None, description="The show store as vessels reach it on shore WiFi; None = showstore_url"
    )
    telemetry_url: str = Field(default="http://127.0.0.1:8704", description="Telemetry (fleet view)")
    sim_workers: int = Field(default=2, ge=2, le=64, description="Processes a SITL validation job uses [1]")
    audit_max: int = Field(default=100_000, ge=100, description="Audit entries kept (a capped stream) [1]")
