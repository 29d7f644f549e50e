"""`wow report`'s ground truth: the closest approach of any two simulated hulls, from their truth logs."""

from __future__ import annotations

from pathlib import Path

import pytest
from wow_cli.demo_cmd import truth_min_separation_m
from wow_proto.sim import TruthSample


def _log(data: Path, vid: str, rows: list[tuple[float, float, float]]) -> None:
    path = data / "vessels" / vid / "truth.jsonl"
    path.parent.mkdir(parents=True)
    lines = [TruthSample(gps_time_s=t, x_m=x, y_m=y, heading_rad=0.0).model_dump_json() for t, x, y in rows]
    path.write_text("\n".join(lines) + "\n{cut short")  # a kill can leave half a line


def test_the_closest_approach_counts_only_times_both_were_there_and_only_since_the_start(
    tmp_path: Path,
) -> None:
    _log(tmp_path, "vessel-01", [(100.0, 0.0, 0.0), (100.1, 0.0, 0.0), (100.2, 0.0, 0.0), (99.0, 0.1, 0.0)])
    _log(tmp_path, "vessel-02", [(100.0, 3.0, 0.0), (100.1, 2.0, 0.0), (100.3, 0.5, 0.0), (99.0, 0.2, 0.0)])
    assert truth_min_separation_m(tmp_path, since_gps_s=99.5) == pytest.approx(2.0)
    assert truth_min_separation_m(tmp_path, since_gps_s=0.0) == pytest.approx(0.1)
    assert truth_min_separation_m(tmp_path / "nothing", since_gps_s=0.0) is None
