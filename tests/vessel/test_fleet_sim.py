"""`wow sim` end to end: a small fleet flies the built-in show from an unknown heading, scored on truth."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from wow_vessel.cli import main as vessel_main
from wow_vessel.sim import testshow
from wow_vessel.sim.fleet import SimSpec, min_separation_m, run

from tests.support.shows import line_show


def test_the_test_show_moves_at_up_to_0_6_mps_and_never_crowds() -> None:
    t = np.arange(3001) / 10
    for n in (1, 8, 24, 200):
        x, y, _ = testshow.formation(n, t)
        speed = np.hypot(np.gradient(x, t, axis=0), np.gradient(y, t, axis=0))
        assert 0.5 < speed.max() <= 0.6
        closest = min_separation_m(np.stack([x, y], axis=2)[::10])
        assert (closest is None) if n == 1 else (closest is not None and closest > 2.0)


def test_a_small_fleet_flies_within_spec_and_reports_per_vessel() -> None:
    report = run(SimSpec(vessels=3, scenario="lake-moderate", duration_s=40.0, keep_truth=True))
    assert report.vessels == 3 and len(report.per_vessel) == 3
    assert report.show_s == pytest.approx(40.1, abs=0.11)
    assert report.pos_rmse_m < 0.03 and report.max_pos_err_m < 0.15
    assert report.min_separation_m is not None and report.min_separation_m > 2.0
    assert 0 < report.tick_p50_ms <= report.tick_p99_ms
    rows = report.truth["vessel-02"]
    assert len(rows) == 401 and rows[0][0] == pytest.approx(0.0, abs=0.011)
    assert all(math.isfinite(v) for v in rows[-1])


def test_cli_prints_json_and_writes_truth(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "truth.json"
    code = vessel_main(
        ["sim", "--vessels", "2", "--scenario", "calm", "--duration", "5", "--json", "--truth-out", str(out)]
    )
    assert code == 0
    report = json.loads(capsys.readouterr().out)
    assert report["vessels"] == 2 and set(report) >= {"pos_rmse_m", "heading_rmse_deg", "tick_p99_ms"}
    truth = json.loads(out.read_text())
    assert truth["columns"] == ["t_s", "x_m", "y_m", "heading_rad"]
    assert set(truth["vessels"]) == {"vessel-01", "vessel-02"}
    assert len(truth["vessels"]["vessel-01"]) == 51


def test_cli_refuses_bad_input(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert vessel_main(["sim", "--vessels", "0"]) == 2
    show = tmp_path / "show.wowshow"
    show.write_bytes(testshow.build(2))
    assert vessel_main(["sim", "--vessels", "5", "--show", str(show)]) == 2
    assert "cannot fly 5" in capsys.readouterr().err


def test_sim_refuses_a_show_that_breaks_its_limits_unless_told(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    fast = tmp_path / "fast.wowshow"
    fast.write_bytes(line_show(2, duration_s=6.0, speed_mps=1.2))  # above the default 0.8 m/s
    args = ["sim", "--vessels", "2", "--scenario", "calm", "--duration", "2", "--show", str(fast)]
    assert vessel_main(args) == 2
    err = capsys.readouterr().err
    assert "speed: vessel-01 reaches 1.2 m/s (limit 0.8)" in err and "refusing" in err
    assert vessel_main([*args, "--allow-invalid", "--json"]) == 0
    flown = capsys.readouterr()
    assert "speed: vessel-01" in flown.err and json.loads(flown.out)["vessels"] == 2
    calm = tmp_path / "calm.wowshow"
    calm.write_bytes(line_show(2, duration_s=6.0, speed_mps=0.3))
    assert vessel_main(["sim", "--vessels", "2", "--duration", "2", "--show", str(calm), "--json"]) == 0
