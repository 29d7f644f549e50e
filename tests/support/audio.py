"""Generated test audio (the synthesis lives in wow_audio.synth, shared with the example project)."""

from __future__ import annotations

from pathlib import Path

import soundfile as sf
from wow_audio.synth import click_track

__all__ = ["click_track", "write_click_track"]


def write_click_track(path: Path, fmt: str = "WAV", **kw: object) -> Path:
    sr = int(kw.pop("sr", 48_000))  # type: ignore[call-overload]
    data = click_track(sr=sr, **kw)  # type: ignore[arg-type]
    sf.write(str(path), data, sr, format=fmt)
    return path
