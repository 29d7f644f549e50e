"""The beat's metrical level: keep the tracked beat, or take every other one, or add one between each two.

The network and the tempo comb settle on the fastest strong periodicity. In music with a drum kit that is
often the hi-hat's eighth notes: the notated beat's off-beats fire the network nearly as hard as the beats,
and the tracker runs at twice the notated tempo. In other music the tracker takes every other beat.

A small multinomial logistic model reads a handful of numbers of the tracked grid (its tempo, how the
network's beat and downbeat activations alternate from beat to beat, how strong the half-way points are)
and says which of the three grids the notated beat is. Its weights (`level.json`) are fitted by
`bench/rhythm_level_fit.py` on the evaluation set's tuning splits; the file says on which.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
LEVEL_PATH = Path(__file__).with_name("level.json")
LEVELS = ("keep", "halve", "double")
FEATURES = (
    "log2_tempo",
    "beat_alternation",
    "halfway_beat",
    "down_alternation",
    "bass_alternation",
    "halfway_onsets",
)
MIN_BEATS = 16
"""Fewer tracked beats than this, and the grid is kept: the alternations need a few bars to mean anything."""
MIN_HALVED_BPM = 40.0
MAX_DOUBLED_BPM = 208.0
"""A level is only taken within what a listener taps (the metronome's range) [beats/min]."""
EPS = 1e-3


def _at(x: F64, times_s: F64, fps: float) -> F64:
    """x's maximum within ±20 ms of each time."""
    frames = np.clip(np.round(times_s * fps).astype(np.int64), 0, len(x) - 1)
    return np.array([x[max(0, f - 2) : f + 3].max(initial=0.0) for f in frames], dtype=np.float64)


def _alternation(values: F64) -> float:
    """log of the stronger phase's median over the weaker's, beats taken two by two [1]."""
    a, b = float(np.median(values[0::2])), float(np.median(values[1::2]))
    return float(np.log((max(a, b) + EPS) / (min(a, b) + EPS)))


def _halfway(x: F64, beats_s: F64, fps: float) -> float:
    """log of x's median half-way between beats over its median on them [1]."""
    mids = (beats_s[:-1] + beats_s[1:]) / 2
    return float(np.log((np.median(_at(x, mids, fps)) + EPS) / (np.median(_at(x, beats_s, fps)) + EPS)))


def level_features(
    beat_act: F64, down_act: F64, onsets: F64, bass: F64, beats_s: F64, fps: float
) -> F64:
    """The model's inputs (FEATURES, in order) for one tracked grid [s; track time]."""
    tempo_bpm = 60.0 / float(np.median(np.diff(beats_s)))
    return np.array(
        [
            np.log2(tempo_bpm / 120.0),
            _alternation(_at(beat_act, beats_s, fps)),
            _halfway(beat_act, beats_s, fps),
            _alternation(_at(down_act, beats_s, fps)),
            _alternation(_at(bass, beats_s, fps)),
            _halfway(onsets, beats_s, fps),
        ],
        dtype=np.float64,
    )


@dataclass(frozen=True)
class LevelModel:
    mean: F64
    scale: F64
    weights: F64
    """len(LEVELS) × (len(FEATURES) + 1): per level, a bias and a weight per standardised feature."""

    def probabilities(self, features: F64) -> F64:
        z = np.concatenate([[1.0], (features - self.mean) / self.scale])
        logits = self.weights @ z
        e = np.exp(logits - logits.max())
        return np.asarray(e / e.sum(), dtype=np.float64)


@functools.cache
def installed_model() -> LevelModel | None:
    """The fitted model shipped with the package, or None where it is not installed."""
    if not LEVEL_PATH.exists():
        return None
    doc = json.loads(LEVEL_PATH.read_text())
    if tuple(doc["features"]) != FEATURES or tuple(doc["levels"]) != LEVELS:
        raise ValueError(f"{LEVEL_PATH} was fitted on other features or levels: refit it")
    return LevelModel(
        np.asarray(doc["mean"], dtype=np.float64),
        np.asarray(doc["scale"], dtype=np.float64),
        np.asarray(doc["weights"], dtype=np.float64),
    )


def choose_level(features: F64, model: LevelModel) -> str:
    return LEVELS[int(np.argmax(model.probabilities(features)))]


def halve(beats_s: F64, beat_act: F64, fps: float) -> F64:
    """Every other beat: the phase on which the network's beat activation is the stronger."""
    strength = _at(beat_act, beats_s, fps)
    phase = 0 if np.sum(strength[0::2]) >= np.sum(strength[1::2]) else 1
    return np.asarray(beats_s[phase::2], dtype=np.float64)


def double(beats_s: F64) -> F64:
    return np.sort(np.concatenate([beats_s, (beats_s[:-1] + beats_s[1:]) / 2]))


def settle(
    beats_s: F64,
    beat_act: F64,
    down_act: F64,
    onsets: F64,
    bass: F64,
    fps: float,
    model: LevelModel | None,
) -> F64:
    """The tracked beats at the level the model reads as the notated beat's (unchanged without a model,
    with too few beats, or where the other level would leave the tappable range)."""
    if model is None or len(beats_s) < MIN_BEATS:
        return beats_s
    level = choose_level(level_features(beat_act, down_act, onsets, bass, beats_s, fps), model)
    tempo_bpm = 60.0 / float(np.median(np.diff(beats_s)))
    if level == "halve" and tempo_bpm / 2 >= MIN_HALVED_BPM:
        return halve(beats_s, beat_act, fps)
    if level == "double" and tempo_bpm * 2 <= MAX_DOUBLED_BPM:
        return double(beats_s)
    return beats_s
