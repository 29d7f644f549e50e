"""The metrical-level step: which grid it picks, and that it never leaves the tappable range."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_audio.rhythm import level
from wow_audio.rhythm.level import FEATURES, LEVELS, LevelModel

FPS = 100.0


def _grid(bpm: float, seconds: float = 30.0) -> np.ndarray:
    return np.arange(1.0, seconds, 60.0 / bpm)


def _activation(beats_s: np.ndarray, heights: tuple[float, float], seconds: float = 31.0) -> np.ndarray:
    """Peaks on the beats, alternating between the two heights."""
    act = np.zeros(int(seconds * FPS))
    for i, t in enumerate(beats_s):
        act[int(round(t * FPS))] = heights[i % 2]
    return act


def _always(choice: str) -> LevelModel:
    """A model whose bias alone picks `choice`."""
    weights = np.zeros((len(LEVELS), len(FEATURES) + 1))
    weights[LEVELS.index(choice), 0] = 5.0
    return LevelModel(np.zeros(len(FEATURES)), np.ones(len(FEATURES)), weights)


def test_halving_keeps_the_phase_the_network_hears_as_the_beat() -> None:
    beats = _grid(180.0)
    act = _activation(beats, (0.3, 0.9))  # odd beats are the notated ones
    halved = level.halve(beats, act, FPS)
    np.testing.assert_allclose(halved, beats[1::2])


@given(st.floats(60.0, 200.0), st.integers(16, 80))
@settings(max_examples=50, deadline=None)
def test_doubling_then_halving_on_the_stronger_phase_gives_the_grid_back(bpm: float, n: int) -> None:
    beats = 1.0 + np.arange(n) * 60.0 / bpm
    doubled = level.double(beats)
    assert len(doubled) == 2 * n - 1
    act = _activation(doubled, (1.0, 0.2), seconds=float(doubled[-1]) + 1.0)
    np.testing.assert_allclose(level.halve(doubled, act, FPS), beats)


def test_settle_follows_the_model_within_the_tappable_range() -> None:
    fast = _grid(180.0)
    act = _activation(fast, (0.9, 0.6))
    flat = np.zeros_like(act)
    args = (act, flat, act, flat, FPS)
    assert len(level.settle(fast, *args, _always("halve"))) == pytest.approx(len(fast) / 2, abs=1)
    assert level.settle(fast, *args, _always("keep")) is fast
    assert level.settle(fast, *args, None) is fast
    # Doubling 180 would leave the metronome's range; halving 60 would not, halving 70 would not either.
    assert level.settle(fast, *args, _always("double")) is fast
    slow = _grid(70.0)
    assert len(level.settle(slow, *args, _always("double"))) == 2 * len(slow) - 1
    very_slow = _grid(70.0, seconds=60.0)
    assert level.settle(very_slow, *args, _always("halve")) is very_slow


def test_a_short_grid_is_kept() -> None:
    beats = _grid(180.0, seconds=5.0)
    act = _activation(beats, (0.9, 0.1))
    flat = np.zeros_like(act)
    assert level.settle(beats, act, flat, act, flat, FPS, _always("halve")) is beats


def test_the_features_say_which_phase_alternates() -> None:
    beats = _grid(180.0)
    even = _activation(beats, (0.8, 0.8))
    alternating = _activation(beats, (0.9, 0.3))
    flat = np.zeros_like(even)
    steady = level.level_features(even, flat, even, flat, beats, FPS)
    uneven = level.level_features(alternating, flat, alternating, flat, beats, FPS)
    assert steady.shape == (len(FEATURES),)
    assert np.all(np.isfinite(uneven))
    i = FEATURES.index("beat_alternation")
    assert steady[i] == pytest.approx(0.0, abs=1e-9)
    assert uneven[i] > 0.9
    assert steady[FEATURES.index("log2_tempo")] == pytest.approx(np.log2(180 / 120), abs=0.01)


def test_the_shipped_model_matches_the_features_it_reads() -> None:
    model = level.installed_model()
    assert model is not None, "level.json is missing: fit it with `python -m bench.rhythm_level_fit --write`"
    assert model.weights.shape == (len(LEVELS), len(FEATURES) + 1)
    p = model.probabilities(np.zeros(len(FEATURES)))
    assert p.sum() == pytest.approx(1.0)
