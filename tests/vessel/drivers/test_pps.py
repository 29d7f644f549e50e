"""The kernel's PPS assert line, read and moved onto the monotonic clock."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
from wow_vessel.drivers.pps import PpsError, PpsInput, parse_assert


@given(st.integers(1, 2**33), st.integers(0, 999_999_999), st.integers(1, 2**31))
def test_assert_lines_round_trip(sec: int, nsec: int, seq: int) -> None:
    edge = parse_assert(f"{sec}.{nsec:09d}#{seq}\n")
    assert edge is not None and edge[1] == seq
    assert abs(edge[0] - sec - nsec * 1e-9) < 1e-6  # a float of Unix seconds keeps ~0.1 µs till 2242


def test_before_the_first_edge_and_garbage() -> None:
    assert parse_assert("0.000000000#0\n") is None
    for bad in ("", "garbage", "12.5", "a.b#c", "-1.000000000#3"):
        with pytest.raises(PpsError):
            parse_assert(bad)


def test_each_edge_is_reported_once_on_the_monotonic_clock(tmp_path: Path) -> None:
    path = tmp_path / "assert"
    path.write_text("0.000000000#0\n")
    pps = PpsInput(path, realtime=lambda: 1000.25, monotonic=lambda: 50.25)
    assert pps.poll() is None
    path.write_text("1000.000000000#1\n")
    assert pps.poll() == pytest.approx(50.0)
    assert pps.poll() is None
    with pytest.raises(PpsError, match="pps-gpio"):
        PpsInput(tmp_path / "missing")
