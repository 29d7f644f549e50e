"""Project documents and audio contexts for compiler tests: small fleets, known beats."""

from __future__ import annotations

import uuid
from typing import Any

import numpy as np
from wow_planner.compile.audio import AudioContext
from wow_proto.geo import Polygon
from wow_proto.project import FleetConfig, Project

PID = "11111111-2222-4333-8444-555555555555"


def cid(name: str) -> str:
    return str(uuid.uuid5(uuid.UUID(PID), name))


def clip(name: str, start: float, duration: float, params: dict[str, Any], **extra: Any) -> dict[str, Any]:
    return {"id": cid(name), "start_s": start, "duration_s": duration, "params": params, **extra}


def project(n: int = 4, duration_s: float = 20.0, **tracks: list[dict[str, Any]]) -> Project:
    ring = clip("ring", 0, duration_s, {"shape": {"kind": "circle"}, "scale_m": 10.0})
    motion = tracks.pop("motion", [ring])
    return Project.model_validate(
        {
            "id": PID,
            "name": "test",
            "duration_s": duration_s,
            "fleet": FleetConfig(vessel_count=n, area=Polygon.rectangle(80, 60)).model_dump(),
            "tracks": {"motion": motion, **tracks},
        }
    )


def beats_audio(beats_s: list[float], duration_s: float = 20.0, rate_hz: float = 100.0) -> AudioContext:
    """Beats where asked (every fourth a downbeat), RMS rising linearly, bass pulsing on the beats."""
    t = np.arange(0, duration_s + 1e-9, 1 / rate_hz)
    beats = np.asarray(beats_s)
    near = np.min(np.abs(t[:, None] - beats[None, :]), axis=1) if len(beats) else np.full(len(t), 9.0)
    return AudioContext(
        frame_t_s=t,
        envelopes={
            "rms": t / duration_s,
            "bass": np.exp(-near / 0.05),
            "onset_strength": np.exp(-near / 0.02),
        },
        beats_s=beats,
        downbeats_s=beats[::4],
        onsets_s=beats,
        fingerprint=f"beats:{beats_s}",
    )
