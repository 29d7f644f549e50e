"""The benches' shared timing record."""

from __future__ import annotations

import pytest

from bench.common import Timing


def test_a_timing_per_unit_divides_every_round() -> None:
    t = Timing((2.0, 6.0, 4.0)).per(4)
    assert t.samples == (0.5, 1.5, 1.0)
    assert t.median_s == pytest.approx(1.0) and t.min_s == 0.5 and t.max_s == 1.5
