"""The example project: three minutes for twelve vessels on the repo's own generated 120 BPM track.

It uses every light effect, every jet mode, every modulation stage and trigger pattern, audio-reactive
motion of each kind (scale breathing on RMS, rotation stepping on beats, a radius pulse on bass peaks), and
one transition of each mode (LSAP, manual and SCP). It is laid out to pass validation.
"""

from __future__ import annotations

import math
import uuid
from typing import Any

from wow_proto.curves import Curve
from wow_proto.geo import Polygon
from wow_proto.project import AudioRef, FleetConfig, Project, Tracks

PROJECT_ID = "0d7c2a0e-2f8b-4c7e-9a3e-5e1f3c9b2a01"
DURATION_S = 180.0
VESSELS = 12
_NS = uuid.UUID(PROJECT_ID)


def _id(name: str) -> str:
    return str(uuid.uuid5(_NS, name))


def _clip(name: str, start: float, duration: float, params: dict[str, Any], **extra: Any) -> dict[str, Any]:
    return {
        "id": _id(name),
        "label": name,
        "start_s": start,
        "duration_s": duration,
        "params": params,
        **extra,
    }


def _curve(*points: tuple[float, float], easing: str = "linear") -> Curve:
    return Curve.model_validate({"keyframes": [{"t_s": t, "value": v, "easing": easing} for t, v in points]})


def _motion() -> list[dict[str, Any]]:
    return [
        _clip(
            "ring",
            0,
            25,
            {
                "shape": {"kind": "circle"},
                "scale_m": 16.0,
                "curves": {"rotation_rad": _curve((0, 0), (25, math.pi / 3), easing="smoothstep")},
            },
        ),
        _clip(
            "grid, breathing",
            40,
            22,
            {
                "shape": {"kind": "grid", "rows": 3, "cols": 4},
                "scale_m": 14.0,
                "aspect": 0.6,
                "modulators": [
                    {
                        "target": "scale",
                        "depth": 1.0,
                        "source": {"kind": "feature", "feature": "rms"},
                        "smoothing_s": 2.0,
                    }
                ],
            },
        ),
        _clip(
            "star, stepping",
            77,
            23,
            {
                "shape": {"kind": "star", "points": 6},
                "scale_m": 18.0,
                "modulators": [
                    {
                        "target": "rotation",
                        "depth": 0.01,
                        "source": {"kind": "trigger", "trigger": "beats"},
                        "smoothing_s": 1.0,
                    }
                ],
            },
        ),
        _clip(
            "heart, bass pulse",
            130,
            14,
            {
                "shape": {"kind": "heart"},
                "scale_m": 18.0,
                "y_m": 2.0,
                "modulators": [
                    {
                        "target": "scale",
                        "depth": 0.6,
                        "source": {"kind": "feature", "feature": "band", "band": "bass"},
                        "smoothing_s": 2.0,
                    }
                ],
            },
        ),
        _clip(
            "spiral",
            162,
            18,
            {"shape": {"kind": "spiral", "turns": 1.5}, "scale_m": 20.0, "heading_mode": "tangent"},
        ),
    ]


def _transitions() -> list[dict[str, Any]]:
    return [
        _clip("to the grid (LSAP)", 25, 15, {"mode": "lsap", "profile": "min-jerk", "smoothness": 0.6}),
        _clip("to the star (manual)", 62, 15, {"mode": "manual", "profile": "smoothstep"}),
        _clip("to the heart (SCP)", 100, 30, {"mode": "scp"}),
        _clip(
            "to the spiral (trapezoid)", 144, 18, {"mode": "lsap", "profile": "trapezoid", "stagger_s": 0.2}
        ),
    ]


def _lights() -> list[dict[str, Any]]:
    return [
        _clip("blue wash", 0, 20, {"effect": {"kind": "solid", "color": "#1040ff"}}),
        _clip("dawn", 20, 25, {"effect": {"kind": "fade", "from_color": "#1040ff", "to_color": "#ffb000"}}),
        _clip(
            "gradient by x",
            45,
            25,
            {"effect": {"kind": "gradient", "by": "x", "colors": ["#ff0040", "#40ff00", "#0040ff"]}},
        ),
        _clip(
            "index gradient, inner ring",
            45,
            25,
            {
                "zones": ["internal"],
                "effect": {"kind": "gradient", "by": "index", "colors": ["#ffffff", "#ff00ff"]},
            },
            layer=1,
        ),
        _clip(
            "rainbow chase",
            70,
            40,
            {
                "effect": {"kind": "rainbow", "speed_hz": 0.3, "spread": 1.0},
                "curves": {"speed_hz": _curve((0, 0.2), (40, 0.8))},
            },
        ),
        _clip("strobe hit", 108, 2, {"effect": {"kind": "strobe", "rate_hz": 8.0}}, layer=2),
        _clip("heart pulse", 110, 40, {"effect": {"kind": "pulse", "color": "#ff2050", "rate_hz": 2.0}}),
        _clip(
            "sparkle finale",
            150,
            30,
            {
                "effect": {"kind": "sparkle", "color": "#fff0c0", "density": 0.3},
                "curves": {"density": _curve((0, 0.1), (30, 0.9))},
            },
        ),
    ]


def _jets() -> list[dict[str, Any]]:
    return [
        _clip(
            "rising columns",
            10,
            60,
            {"mode": "on", "height_m": 3.0, "curves": {"height_m": _curve((0, 0.5), (60, 5.5))}},
        ),
        _clip("valves off", 70, 15, {"mode": "off"}),
        _clip("pulsing jets", 85, 95, {"mode": "pulse", "height_m": 4.0, "pulse_rate_hz": 1.0}),
    ]


def _intensity() -> list[dict[str, Any]]:
    env = {"kind": "feature", "feature": "rms"}
    return [
        _clip(
            "breathe with the music",
            0,
            45,
            {
                "source": env,
                "chain": [
                    {"kind": "gain", "gain": 1.5, "offset": 0.1},
                    {"kind": "clamp", "min": 0.2, "max": 1.0},
                    {"kind": "gamma", "gamma": 1.8},
                    {"kind": "smooth", "attack_s": 0.02, "release_s": 0.4},
                ],
            },
        ),
        _clip(
            "jump on the beat",
            45,
            40,
            {
                "source": {"kind": "trigger", "trigger": "beats"},
                "pattern": {"kind": "jumping", "order": "sequential", "decay_s": 0.35},
            },
        ),
        _clip(
            "flash on downbeats",
            85,
            40,
            {
                "source": {"kind": "trigger", "trigger": "downbeats"},
                "pattern": {"kind": "flash", "dim_depth": 0.8, "lead_s": 0.3},
            },
        ),
        _clip(
            "bass peaks, random",
            125,
            25,
            {
                "target": "both",
                "source": {
                    "kind": "trigger",
                    "trigger": "band_peaks",
                    "band": "bass",
                    "height": 0.3,
                    "distance_s": 0.25,
                },
                "pattern": {"kind": "jumping", "order": "random", "group_size": 3, "seed": 7},
            },
        ),
        _clip(
            "onset gate, inverted",
            150,
            30,
            {
                "zones": ["submersible"],
                "source": {"kind": "feature", "feature": "onset_strength"},
                "chain": [
                    {"kind": "gate", "threshold": 0.3},
                    {"kind": "invert"},
                    {"kind": "curve", "points": [[0, 0.2], [1, 1]]},
                ],
            },
        ),
    ]


def example_project(audio_id: str, audio_duration_s: float = DURATION_S) -> Project:
    doc = {
        "id": PROJECT_ID,
        "name": "Way of Water: example",
        "duration_s": DURATION_S,
        "fleet": FleetConfig(vessel_count=VESSELS, area=Polygon.rectangle(80.0, 60.0)).model_dump(),
        "audio": AudioRef(audio_id=audio_id, filename="audio.wav", duration_s=audio_duration_s).model_dump(),
        "tracks": Tracks.model_validate(
            {
                "motion": _motion(),
                "transition": _transitions(),
                "light": _lights(),
                "jet": _jets(),
                "intensity": _intensity(),
            }
        ).model_dump(),
        "markers": [{"t_s": t, "label": label} for t, label in ((0, "intro"), (85, "drop"), (150, "finale"))],
    }
    return Project.model_validate(doc)
