"""Settings of the audio service; environment prefix WOW_AUDIO_."""

from __future__ import annotations

from typing import ClassVar

from pydantic_settings import SettingsConfigDict
from wow_kit.settings import ServiceSettings


class AudioSettings(ServiceSettings):
    model_config = SettingsConfigDict(env_prefix="WOW_AUDIO_", extra="ignore", frozen=True)
    service_name: ClassVar[str] = "audio"
    port: int = 8701
