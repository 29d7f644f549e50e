"""Settings of the audio service; environment prefix WOW_AUDIO_."""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field, field_validator
from pydantic_settings import SettingsConfigDict
from wow_kit.settings import ServiceSettings


class AudioSettings(ServiceSettings):
    model_config = SettingsConfigDict(env_prefix="WOW_AUDIO_", extra="ignore", frozen=True)
    service_name: ClassVar[str] = "audio"
    port: int = 8701
    max_upload_mb: int = Field(default=200, gt=0, description="Upload size limit [MB]")
    max_duration_min: float = Field(default=30.0, gt=0, description="Track length limit [min]")
    warm_up: bool = Field(default=True, description="Compile the pipeline's numba kernels at start-up")
    rhythm_backend: str = Field(
        default="wow", description="Beat tracker: wow (default, MIT) or librosa (ISC); see docs/rhythm.md"
    )

    @field_validator("rhythm_backend")
    @classmethod
    def _known_backend(cls, value: str) -> str:
        from wow_audio.rhythm.backends import get_backend

        return get_backend(value).name

    @property
    def max_upload_bytes(self) -> int:
        return self.max_upload_mb * 1024 * 1024

    @property
    def max_body_bytes(self) -> int:
        # An upload's multipart body is its file and a little form around it; the upload path refuses an
        # oversized file itself, with its own reasons, so the app-wide limit only stops what it cannot.
        return max(super().max_body_bytes, self.max_upload_bytes + 1024 * 1024)
