"""End to end: `wow up --vessels 8`, the example show staged, validated in SITL, uploaded, flown, broken.

Everything goes through the commands an operator types (wow stage, wow console --send, wow fault, wow
report) against the real stack: services, Mosquitto with its ACL, Redis, and eight SITL vessel agents, each
its own process behind its own LTE emulator. During the show one vessel's receiver clock is skewed (the
shore must flag stale-clock within 2 s), one vessel's link is cut for 60 s (it must keep flying and come
back), one is darkened by the operator, and then the whole fleet is aborted.
"""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TypeVar

import httpx
import pytest
from pydantic import BaseModel
from wow_cli.stack.info import read_stack
from wow_proto.events import AlertFlag
from wow_proto.fleet import AlertLog, FleetView, RunReport, VesselView
from wow_proto.operator import (
    CommandRecord,
    PreflightReport,
    SimJob,
    StartReport,
    ToStartReport,
    UploadReport,
)
from wow_proto.telemetry import VesselFault, VesselMode
from wow_proto.timebase import gps_from_unix

from tests.support.stack import wow_up

pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.timeout(900)]
VESSELS = 8
M = TypeVar("M", bound=BaseModel)


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    data = tmp_path_factory.mktemp("e2e") / "wow"
    args = ("--vessels", str(VESSELS), "--scenario", "lake-moderate")
    with wow_up(data, *args, log=data.parent / "up.log"):
        yield data


def wow(data: Path, *args: str, timeout_s: float = 300) -> str:
    done = subprocess.run(
        [sys.executable, "-m", "wow_cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout_s,
        check=False,
    )
    assert done.returncode == 0, f"wow {' '.join(args)}: {done.stderr[-2000:]}"
    return done.stdout


def console(data: Path, line: str, model: type[M], timeout_s: float = 300) -> M:
    out = wow(
        data,
        "console",
        "--data-dir",
        str(data),
        "--yes",
        "--wait-s",
        "5",
        "--send",
        line,
        timeout_s=timeout_s,
    )
    return model.model_validate_json(out)


def telemetry(data: Path, path: str, model: type[M]) -> M:
    found = read_stack(data)
    assert found is not None
    return model.model_validate_json(httpx.get(f"{found[0].urls['telemetry']}{path}", timeout=10).content)


def until(what: str, check: Callable[[], bool], timeout_s: float, every_s: float = 0.1) -> float:
    """Poll until check() holds; returns how long it took [s]."""
    t0 = time.monotonic()
    while not check():
        assert time.monotonic() - t0 < timeout_s, f"timed out waiting for {what}"
        time.sleep(every_s)
    return time.monotonic() - t0


def view(data: Path, vid: str) -> VesselView:
    return telemetry(data, f"/v1/fleet/{vid}", VesselView)


def test_the_whole_show_flow_on_eight_sitl_vessels(stack: Path) -> None:
    data = stack
    until("every vessel online", lambda: len(telemetry(data, "/v1/fleet", FleetView).vessels) == VESSELS, 60)
    content_hash = (
        wow(data, "stage", "--data-dir", str(data), "--vessels", str(VESSELS)).strip().splitlines()[-1]
    )

    # Preflight refuses a show that has not flown in SITL, before anything else.
    job = console(data, f"sim {content_hash} lake-moderate", SimJob, timeout_s=600)
    assert job.state == "done" and job.result is not None and job.result.passed, job
    assert job.result.vessels == VESSELS and job.result.min_separation_m >= job.result.min_separation_limit_m

    upload = console(data, f"upload {content_hash}", UploadReport)
    assert upload.ok and {v.show_hash for v in upload.vessels} == {content_hash}
    slot_of = {v.vessel_id: v.slot_id for v in upload.vessels}
    transit = console(data, f"to-start {content_hash} 0.8", ToStartReport)
    assert sorted(transit.accepted) == sorted(slot_of)

    def ready() -> bool:
        return console(data, f"preflight {content_hash}", PreflightReport).ok

    until("a passing preflight", ready, timeout_s=transit.arrive_gps_time_s - _gps_now() + 60, every_s=2)
    start = console(data, f"start {content_hash} 5", StartReport)
    assert sorted(start.accepted) == sorted(slot_of)
    until("the show to start", lambda: _gps_now() > start.start_gps_time_s + 2, 30)
    running = telemetry(data, "/v1/fleet", FleetView)
    assert all(v.telemetry is not None and v.telemetry.mode is VesselMode.RUNNING for v in running.vessels)

    # One vessel's receiver clock runs half a second ahead: the shore flags it on its own, within 2 s.
    skewed, cut, dark = "vessel-03", "vessel-05", "vessel-02"
    before = _gps_now()
    wow(data, "fault", skewed, "--data-dir", str(data), "--clock-skew", "0.5")
    written = float(gps_from_unix((data / "vessels" / skewed / "sim-faults.json").stat().st_mtime))
    until(
        "stale-clock on the skewed vessel",
        lambda: _raised_at(data, skewed, AlertFlag.STALE_CLOCK, before) is not None,
        5,
    )
    flagged = _raised_at(data, skewed, AlertFlag.STALE_CLOCK, before)
    assert (
        flagged is not None and flagged - written <= 2.0 + 0.5
    )  # 0.5 s: how often the vessel reads the file

    # One vessel loses its link for 60 s: the shore sees it go, it keeps flying, and it comes back.
    seq_before = _seq(data, cut)
    cut_at = _gps_now()
    wow(data, "fault", cut, "--data-dir", str(data), "--link-cut", "60")
    until(
        "the cut vessel flagged",
        lambda: _raised_at(data, cut, AlertFlag.STALE_TELEMETRY, cut_at) is not None,
        10,
    )

    # The operator darkens one vessel.
    record = console(data, f"lights-off {dark}", CommandRecord)
    assert record.acks and record.acks[-1].result.value == "completed"
    until("the darkened vessel dark", lambda: _dark(view(data, dark)), 5)

    until(
        "the cut vessel back",
        lambda: AlertFlag.STALE_TELEMETRY not in view(data, cut).flags and _gps_now() > cut_at + 60,
        120,
        every_s=1,
    )
    back = view(data, cut)
    assert back.telemetry is not None and back.telemetry.mode is VesselMode.RUNNING
    assert back.telemetry.seq > seq_before + 550  # it kept running (and counting) through the blackout
    assert back.deviation is not None and back.deviation.position_m < 0.5  # and it kept performing

    # Abort, for the whole fleet.
    console(data, "abort all", CommandRecord)
    until(
        "every vessel aborted",
        lambda: all(
            v.telemetry is not None and v.telemetry.mode is VesselMode.ABORTED
            for v in telemetry(data, "/v1/fleet", FleetView).vessels
        ),
        10,
    )

    report = RunReport.model_validate_json(wow(data, "report", "--data-dir", str(data), "--json"))
    assert set(report.vessels) == set(slot_of) and all(s.samples > 100 for s in report.vessels.values())
    assert (
        report.min_separation_m is not None and report.min_separation_m >= job.result.min_separation_limit_m
    )
    raised = {(r.alert.vessel_id, r.alert.flag) for r in report.flags_raised}
    assert {(skewed, AlertFlag.STALE_CLOCK), (cut, AlertFlag.STALE_TELEMETRY)} <= raised
    print(report.model_dump_json(indent=2))  # the run's report, in the CI log


def _gps_now() -> float:
    return float(gps_from_unix(time.time()))


def _raised_at(data: Path, vid: str, flag: AlertFlag, since_gps_s: float) -> float | None:
    """When the flag was first raised for the vessel since a GPS time, by the shore's log [s; GPS time]."""
    log = telemetry(data, "/v1/alerts?limit=500", AlertLog)
    times = [
        r.at_gps_s
        for r in log.alerts
        if r.alert.vessel_id == vid and r.alert.flag is flag and r.alert.active and r.at_gps_s >= since_gps_s
    ]
    return min(times) if times else None


def _seq(data: Path, vid: str) -> int:
    t = view(data, vid).telemetry
    assert t is not None
    return t.seq


def _dark(v: VesselView) -> bool:
    t = v.telemetry
    if t is None:
        return False
    zones = (t.lights.internal, t.lights.waterline, t.lights.submersible)
    return VesselFault.DARKENED in t.faults and all(z.intensity == 0 for z in zones) and not t.jet.on
