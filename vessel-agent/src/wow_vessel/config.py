"""The agent's config file, as installed on the Pi's SD card (see deploy/vessel/README.md for the paths)."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator
from wow_proto.geo import GeoPoint

from wow_vessel.pi.devices import DeviceMap

DEFAULT_CONFIG = Path("/etc/wow-vessel/agent.toml")


class AgentFile(BaseModel):
    model_config = ConfigDict(extra="forbid")

    vessel_id: str = Field(pattern=r"^[a-z0-9][a-z0-9-]{0,31}$")
    broker: str = Field(description="mqtt://host:port of the shore broker")
    mqtt_username: str | None = Field(
        default=None, description="Defaults to the vessel id, as the ACL expects"
    )
    mqtt_password_file: Path | None = Field(default=None, description="File holding the MQTT password")
    fleet_key_file: Path | None = Field(default=None, description="File holding the command signing key")
    show_dir: Path = Field(default=Path("/var/lib/wow-vessel/shows"), description="Show store on the SD card")
    backend: Literal["pi", "sitl"] = "pi"
    scenario: str = Field(default="calm", description="SITL only: the environment")
    home_x_m: float = Field(default=0.0, description="Home point east [m; local ENU]")
    home_y_m: float = Field(default=0.0, description="Home point north [m; local ENU]")
    site_origin: GeoPoint | None = Field(
        default=None,
        description="The lake's local ENU origin, the same as its shows' (the pi backend needs it: GNSS "
        "positions are turned into metres about it)",
    )
    devices: DeviceMap = Field(default_factory=DeviceMap, description="Where the boat's devices are")

    @model_validator(mode="after")
    def _pi_needs_an_origin(self) -> AgentFile:
        if self.backend == "pi" and self.site_origin is None:
            raise ValueError("backend 'pi' needs site_origin (lat_deg, lon_deg, alt_m of the show origin)")
        return self

    def state_dir(self) -> Path:
        """The agent's own storage: beside the show directory (the replay window lives here)."""
        return self.show_dir.parent

    @classmethod
    def load(cls, path: Path) -> AgentFile:
        return cls.model_validate(tomllib.loads(path.read_text()))

    def secret(self, path: Path | None, env_value: str | None) -> str | None:
        if env_value:
            return env_value
        return path.read_text().strip() if path is not None and path.exists() else None
