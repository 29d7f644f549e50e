"""Rhythm backends: the trackers an analysis can use, each with its licence stated where it is chosen.

- ``wow`` (default): this package's tracker (a small TCN trained here on public-domain renders, or the
  SuperFlux-style activation without it; comb tempogram, beat-period HMM, meter HMM over the network's
  downbeat odds and harmony and bass evidence). MIT, like the project, weights included.
- ``librosa``: ``librosa.beat.beat_track`` with 4/4 bars from the first beat; ISC. The baseline.
- ``none``: no tracking, for songs whose grid comes from a MIDI tempo map or the artist.

madmom's RNN + DBN tracker scores higher on recorded music, but its model weights are CC BY-NC-SA 4.0 (no
commercial use) and its PyPI release does not build on Python 3.11; it is not offered until an install that
works here exists (see docs/rhythm.md).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from wow_audio.rhythm import F32, RhythmResult, Section, analyse_rhythm

DEFAULT_BACKEND = "wow"


class UnknownBackendError(ValueError):
    """A backend name that is not offered here."""


@dataclass(frozen=True)
class Backend:
    name: str
    licence: str
    summary: str
    run: Callable[[F32, int], RhythmResult]


def _librosa(mono: F32, sr: int) -> RhythmResult:
    import librosa

    tempo, frames = librosa.beat.beat_track(y=mono, sr=sr, units="frames")
    beats = librosa.frames_to_time(frames, sr=sr)
    duration = len(mono) / sr
    if len(beats) < 4:
        return RhythmResult.no_pulse(duration)
    positions = (np.arange(len(beats)) % 4 + 1).astype(np.int64)
    bpm = float(np.atleast_1d(tempo)[0])
    return RhythmResult(
        bpm,
        beats,
        positions,
        np.full(len(beats), 4, dtype=np.int64),
        np.full(len(beats), 0.5),
        True,
        [Section(0.0, duration, bpm, 4, 0.5)],
    )


BACKENDS: dict[str, Backend] = {
    "wow": Backend(
        "wow", "MIT (Way of Water; no model weights)", "beats, downbeats and meter", analyse_rhythm
    ),
    "librosa": Backend("librosa", "ISC (librosa)", "beats only, 4/4 assumed", _librosa),
}


def get_backend(name: str) -> Backend:
    try:
        return BACKENDS[name]
    except KeyError:
        raise UnknownBackendError(
            f"unknown rhythm backend {name!r}; choose one of {', '.join(BACKENDS)}"
        ) from None
