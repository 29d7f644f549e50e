"""Settings of the operator service; environment prefix WOW_OPERATOR_."""

from __future__ import annotations

from typing import ClassVar

from pydantic_settings import SettingsConfigDict
from wow_kit.settings import ServiceSettings


class OperatorSettings(ServiceSettings):
    model_config = SettingsConfigDict(env_prefix="WOW_OPERATOR_", extra="ignore", frozen=True)
    service_name: ClassVar[str] = "operator"
    port: int = 8705
