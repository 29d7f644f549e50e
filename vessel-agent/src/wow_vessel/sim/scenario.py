"""Environment scenarios, read from the TOML files shipped with the agent."""

from __future__ import annotations

import tomllib
from importlib import resources

from pydantic import BaseModel, ConfigDict, Field


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Wind(_Strict):
    mean_mps: float = Field(ge=0, description="Mean wind speed [m/s]")
    gust_fraction: float = Field(ge=0, le=1, description="Gust standard deviation over the mean [1]")
    gust_time_constant_s: float = Field(gt=0, description="Gauss–Markov correlation time [s]")
    direction_deg: float = Field(description="Direction the wind blows towards [deg; ENU, CCW from east]")


class Current(_Strict):
    speed_mps: float = Field(ge=0, description="Mean current speed [m/s]")
    direction_deg: float = Field(description="Direction the water flows towards [deg; ENU]")
    variation_fraction: float = Field(ge=0, le=1, description="Slow sinusoidal variation of the speed [1]")
    variation_period_s: float = Field(gt=0, description="Period of that variation [s]")


class Waves(_Strict):
    hs_m: float = Field(ge=0, description="Significant wave height [m]")
    tp_s: float = Field(gt=0, description="Peak period [s]")
    gamma: float = Field(default=3.3, ge=1, description="JONSWAP peak enhancement [1]")
    direction_deg: float = Field(description="Mean direction of travel [deg; ENU]")
    spreading_deg: float = Field(default=20.0, ge=0, description="Directional spread (std) [deg]")


class Scenario(_Strict):
    name: str
    wind: Wind
    current: Current
    waves: Waves


SCENARIOS = ("calm", "lake-moderate", "lagoon-windy")


def load_scenario(name: str) -> Scenario:
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; choose one of {', '.join(SCENARIOS)}")
    text = resources.files("wow_vessel").joinpath("scenarios", f"{name}.toml").read_text()
    return Scenario.model_validate(tomllib.loads(text))
