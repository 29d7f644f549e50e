"""Keyframe curves: how any clip parameter is animated over the clip's time."""

from __future__ import annotations

import itertools
from typing import Literal

from pydantic import Field, model_validator

from wow_proto.base import WowModel

Easing = Literal["step", "linear", "smoothstep", "ease-in", "ease-out"]


class Keyframe(WowModel):
    t_s: float = Field(ge=0, description="Time from the clip start [s]")
    value: float = Field(description="Parameter value, in the animated parameter's unit [–]")
    easing: Easing = Field(default="linear", description="Easing from this keyframe to the next")


class Curve(WowModel):
    """Keyframes in time order for one parameter."""

    keyframes: list[Keyframe] = Field(min_length=1, max_length=10_000)

    @model_validator(mode="after")
    def _ordered(self) -> Curve:
        times = [k.t_s for k in self.keyframes]
        if any(b < a for a, b in itertools.pairwise(times)):
            raise ValueError("keyframes must be in time order")
        return self
