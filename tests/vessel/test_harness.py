"""The SITL bench hooks: a fault file skews the receiver clock and cuts the link; truth is logged at 10 Hz."""

from __future__ import annotations

from pathlib import Path

import pytest
from wow_proto.sim import SimFaults, TruthSample
from wow_proto.vessel import REFERENCE_VESSEL
from wow_vessel.sim.backend import SitlFleet
from wow_vessel.sim.harness import FaultWatcher, TruthLog
from wow_vessel.sim.scenario import load_scenario


class _Lte:
    def __init__(self) -> None:
        self.cuts: list[float] = []

    def cut_for(self, duration_s: float) -> None:
        self.cuts.append(duration_s)


def test_the_fault_file_skews_the_clock_cuts_the_link_and_ignores_garbage(tmp_path: Path) -> None:
    fleet = SitlFleet(load_scenario("calm"), REFERENCE_VESSEL, [(0.0, 0.0, 0.0)], gps_epoch_s=1_450_000_000.0)
    backend, lte, path = fleet.backends[0], _Lte(), tmp_path / "sim-faults.json"
    watcher = FaultWatcher(path, backend, lte, wall_s=lambda: 1000.0)  # type: ignore[arg-type]
    watcher.poll(0.0)  # no file: healthy
    assert backend.clock_offset_s == 0.0
    path.write_text(SimFaults(clock_skew_s=0.5, link_cut_until_unix_s=1060.0).model_dump_json())
    watcher.poll(1.0)
    assert backend.clock_offset_s == pytest.approx(0.5)
    assert float(backend.clock().gps_s) == pytest.approx(1_450_000_000.5, abs=0.02)
    assert lte.cuts == [pytest.approx(60.0)]
    path.write_text("{not json")
    watcher.poll(2.0)
    assert backend.clock_offset_s == pytest.approx(0.5)  # a bad file changes nothing
    path.write_text(SimFaults().model_dump_json())
    watcher.poll(3.0)
    assert backend.clock_offset_s == 0.0 and len(lte.cuts) == 1


def test_truth_is_logged_at_ten_hertz_on_true_gps_time(tmp_path: Path) -> None:
    fleet = SitlFleet(load_scenario("calm"), REFERENCE_VESSEL, [(1.0, 2.0, 0.0)], gps_epoch_s=1_450_000_000.0)
    backend = fleet.backends[0]
    backend.clock_offset_s = 0.5  # the receiver's error must not leak into the truth
    log = TruthLog(tmp_path / "truth.jsonl", backend, lambda: fleet.gps_epoch_s + fleet.t_s)
    for _ in range(100):  # 1 s at 100 Hz
        fleet.step()
        log.step(fleet.t_s)
    log.close()
    rows = [
        TruthSample.model_validate_json(line) for line in (tmp_path / "truth.jsonl").read_text().splitlines()
    ]
    assert len(rows) == 10
    assert rows[0].gps_time_s == pytest.approx(1_450_000_000.01, abs=1e-6)
    assert abs(rows[-1].x_m - 1.0) < 0.05 and abs(rows[-1].y_m - 2.0) < 0.05
