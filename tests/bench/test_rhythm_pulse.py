"""The pulseless signals of bench/rhythm_pulse.py: every kind, at its length, reproducible from its seed."""

from __future__ import annotations

import numpy as np
from scipy.signal import find_peaks

from bench.rhythm_pulse import CLICK_RATES_HZ, SR_HZ, signals


def test_every_kind_at_its_length_and_level_and_the_same_from_the_same_seed() -> None:
    made = dict(signals(seed=0, duration_s=8.0))
    assert set(made) == {"white", "pink", "brown", "gust", *(f"clicks{r}" for r in CLICK_RATES_HZ)}
    for x in made.values():
        assert len(x) == 8 * SR_HZ and np.isfinite(x).all() and 0.005 < float(np.std(x)) < 0.5
    again = dict(signals(seed=0, duration_s=8.0))
    assert all(np.array_equal(made[k], again[k]) for k in made)
    assert not np.array_equal(made["white"], dict(signals(seed=1, duration_s=8.0))["white"])


def test_clicks_come_at_about_their_rate() -> None:
    made = dict(signals(seed=2, duration_s=60.0))
    for rate in CLICK_RATES_HZ:
        x = made[f"clicks{rate}"]
        peaks, _ = find_peaks(np.abs(x), height=0.1, distance=300)  # a click rings for 300 samples
        onsets = len(peaks)
        assert 0.3 * rate * 60 < onsets < 1.5 * rate * 60, (rate, onsets)
