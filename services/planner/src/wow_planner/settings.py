"""Settings of the planner service; environment prefix WOW_PLANNER_."""

from __future__ import annotations

from typing import ClassVar

from pydantic_settings import SettingsConfigDict
from wow_kit.settings import ServiceSettings


class PlannerSettings(ServiceSettings):
    model_config = SettingsConfigDict(env_prefix="WOW_PLANNER_", extra="ignore", frozen=True)
    service_name: ClassVar[str] = "planner"
    port: int = 8702
