"""Settings of the operator service; environment prefix WOW_OPERATOR_."""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field, SecretStr
from pydantic_settings import SettingsConfigDict
from wow_kit.settings import DEV_SIGNING_KEY, ServiceSettings


class OperatorSettings(ServiceSettings):
    model_config = SettingsConfigDict(env_prefix="WOW_OPERATOR_", extra="ignore", frozen=True)
    service_name: ClassVar[str] = "operator"
    port: int = 8705
    signing_key: SecretStr = Field(default=SecretStr(DEV_SIGNING_KEY), description="HMAC key for commands")
    issuer: str = Field(default="operator", max_length=64, description="Who the commands say issued them")
    audit_max: int = Field(default=100_000, ge=100, description="Audit entries kept (a capped stream) [1]")
