"""Keyframe curves: how any clip parameter is animated over the clip's time."""

from __future__ import annotations

import itertools
from typing import Literal

from pydantic import Field, model_validator

from wow_proto.base import WowModel
from wow_proto.timebase import MAX_SHOW_S

MAX_PARAM_VALUE = 1.0e6
"""The largest magnitude a keyframe, a modulator's depth or an intensity stage may give a parameter [its
unit]: far past any parameter's own range (the compiler clamps there), and small enough that the arithmetic
on it stays finite."""

Easing = Literal["step", "linear", "smoothstep", "ease-in", "ease-out"]


class Keyframe(WowModel):
    t_s: float = Field(ge=0, le=MAX_SHOW_S, description="Time from the clip start [s]")
    value: float = Field(
        ge=-MAX_PARAM_VALUE,
        le=MAX_PARAM_VALUE,
        description="Parameter value, in the animated parameter's unit [–]",
    )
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
