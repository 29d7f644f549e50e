"""Settings of the planner service; environment prefix WOW_PLANNER_."""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field
from pydantic_settings import SettingsConfigDict
from wow_kit.settings import ServiceSettings


class PlannerSettings(ServiceSettings):
    model_config = SettingsConfigDict(env_prefix="WOW_PLANNER_", extra="ignore", frozen=True)
    service_name: ClassVar[str] = "planner"
    port: int = 8702
    audio_url: str = Field(default="http://127.0.0.1:8701", description="Audio service, for analyses")
    showstore_url: str = Field(default="http://127.0.0.1:8703", description="Show store, for projects by id")
    workers: int = Field(default=1, ge=0, le=16, description="Compile workers in this process [1]")
    claim_idle_s: float = Field(
        default=15.0, gt=0, description="A job pending this long with a silent worker is taken over [s]"
    )
    preview_cache_mb: int = Field(
        default=96, ge=1, description="Packed previews kept as bases for the Studio's patches [MB]"
    )
    max_body_mb: int = Field(default=64, gt=0, description="Largest request body accepted [MB]")
    max_vessel_seconds: float = Field(
        default=150_000.0,
        gt=0,
        description="Largest show one render may be, vessels × duration [vessel·s]: a render holds ~9 kB "
        "per vessel-second, so this bounds one request near 1.4 GB (200 boats × 12.5 min, 24 × 104 min)",
    )
