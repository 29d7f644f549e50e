"""Settings of the showstore service; environment prefix WOW_SHOWSTORE_."""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field
from pydantic_settings import SettingsConfigDict
from wow_kit.settings import ServiceSettings


class ShowstoreSettings(ServiceSettings):
    model_config = SettingsConfigDict(env_prefix="WOW_SHOWSTORE_", extra="ignore", frozen=True)
    service_name: ClassVar[str] = "showstore"
    port: int = 8703
    max_body_mb: int = Field(default=256, gt=0, description="Largest request body accepted [MB]")
