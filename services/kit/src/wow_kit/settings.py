"""Service settings from the environment, one prefix per service (WOW_AUDIO_, WOW_PLANNER_, …)."""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar

from pydantic import Field, SecretStr, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

DEV_API_TOKEN = "wow-dev-token"
DEV_MQTT_PASSWORD = "wow-dev-mqtt"
DEV_SIGNING_KEY = "wow-dev-signing-key"
_DEFAULT_SECRETS = {DEV_API_TOKEN, DEV_MQTT_PASSWORD, DEV_SIGNING_KEY, ""}


class ServiceSettings(BaseSettings):
    """Settings every service shares. Subclasses set ``service_name``, the env prefix and the port."""

    model_config = SettingsConfigDict(env_prefix="WOW_", extra="ignore", frozen=True)
    service_name: ClassVar[str] = "service"

    dev_mode: bool = Field(default=False, description="Allow the built-in dev secrets")
    host: str = "127.0.0.1"
    port: int = Field(default=8000, ge=0, le=65535)
    listen_fd: int | None = Field(
        default=None,
        ge=0,
        description="A listening socket inherited from the supervisor (wow up), served instead of `port`",
    )
    root_path: str = Field(default="", description="Path prefix when served behind the gateway")
    mqtt_url: str | None = Field(default="mqtt://127.0.0.1:1883", description="None disables MQTT")
    mqtt_username: str | None = None
    mqtt_password: SecretStr = SecretStr(DEV_MQTT_PASSWORD)
    redis_url: str | None = Field(default="redis://127.0.0.1:6379/0", description="None disables Redis")
    redis_prefix: str = Field(default="wow", description="Key prefix, so several stacks can share a Redis")
    api_token: SecretStr = SecretStr(DEV_API_TOKEN)
    """The operator role's token (everything; services call each other with it)."""
    author_token: SecretStr | None = Field(default=None, description="The author role (the Studio)")
    viewer_token: SecretStr | None = Field(default=None, description="The read-only role")
    sim_token: SecretStr | None = Field(default=None, description="The SITL worker: simulation verdicts")
    signing_key: SecretStr = Field(
        default=SecretStr(DEV_SIGNING_KEY), description="HMAC key: fleet commands, and (derived) links"
    )
    data_dir: Path = Path(".wow/data")
    log_level: str = "INFO"
    log_json: bool = True
    mqtt_queue_size: int = Field(default=10_000, ge=1, description="Bound of the incoming message queue [1]")
    max_body_mb: int = Field(default=16, gt=0, description="Largest request body accepted [MB]")

    @property
    def max_body_bytes(self) -> int:
        """The request body limit the app enforces, declared or streamed [bytes]."""
        return self.max_body_mb * 1024 * 1024

    @model_validator(mode="after")
    def _refuse_default_secrets(self) -> ServiceSettings:
        if self.dev_mode:
            return self
        for name in self._secret_fields():
            value = getattr(self, name)
            if isinstance(value, SecretStr) and value.get_secret_value() in _DEFAULT_SECRETS:
                if name == "mqtt_password" and not self.mqtt_username:
                    continue  # anonymous broker: no password in use
                raise ValueError(
                    f"{self.service_name}: {name} is a default secret; set it, or enable dev mode"
                )
        return self

    def _secret_fields(self) -> list[str]:
        return [n for n, f in type(self).model_fields.items() if f.annotation is SecretStr]

    def redis_key(self, *parts: str) -> str:
        return ":".join((self.redis_prefix, self.service_name, *parts))
