"""bench/sections.py's truth and scoring: a medley's sections start at its cuts, a loop is one bar repeated,
and the score counts what an estimate gets wrong."""

from __future__ import annotations

import numpy as np
import pytest

from bench.rhythm_set import Track
from bench.sections import LOOP_S, SR_HZ, Item, loop, medley, score


def _track(downbeats_s: list[float]) -> Track:
    bars = [1] * len(downbeats_s)
    return Track("t", "dev", "t.wav", downbeats_s, downbeats_s, bars, "4/4", 120.0, "steady")


def test_a_medley_starts_a_section_at_every_cut() -> None:
    parts = [np.full(n, 0.1, np.float32) for n in (SR_HZ * 2, SR_HZ * 3, SR_HZ // 2)]
    item = medley(parts)
    assert item.starts_s == [0.0, 2.0, 5.0]
    assert item.duration_s == pytest.approx(5.5)


def test_a_loop_is_the_second_bar_repeated_and_needs_three_downbeats() -> None:
    y = np.random.default_rng(0).normal(size=SR_HZ * 4).astype(np.float32)
    assert loop(_track([0.5, 1.5]), y) is None
    made = loop(_track([0.5, 1.5, 2.5]), y)
    assert made is not None and made.kind == "loop" and made.starts_s == [0.0]
    assert made.duration_s == pytest.approx(LOOP_S)
    bar = made.audio[:SR_HZ]
    assert np.allclose(made.audio[SR_HZ : 2 * SR_HZ], bar)
    corr = np.corrcoef(bar, y[int(1.5 * SR_HZ) : int(2.5 * SR_HZ)])[0, 1]
    assert corr == pytest.approx(1.0)


def test_the_truth_scores_perfectly_and_each_error_is_counted() -> None:
    a = Item("medley", np.zeros(SR_HZ * 60, np.float32), [0.0, 20.0, 40.0])
    b = Item("loop", np.zeros(SR_HZ * 60, np.float32), [0.0])
    perfect = score([a, b], [np.array([0.0, 20.0, 40.0]), np.array([0.0])])
    assert (perfect.f3, perfect.f05, perfect.extra_per_item, perfect.tiny) == (1.0, 1.0, 0.0, 0)
    assert (perfect.loops_split, perfect.loops) == (0, 1)
    # 2 s late at one cut: a hit at 3 s, a miss at 0.5 s; a split loop; a section of 1 s.
    wrong = score([a, b], [np.array([0.0, 22.0, 40.0, 41.0]), np.array([0.0, 30.0])])
    assert wrong.f3 == pytest.approx(0.8)  # 2 of 2 true cuts hit, 2 of 3 found right
    assert wrong.f05 == pytest.approx(0.4)
    assert wrong.loops_split == 1 and wrong.tiny == 1
    assert wrong.extra_per_item == pytest.approx(1.0)
