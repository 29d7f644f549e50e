"""End to end: `wow up --vessels 8`, the example show staged, validated in SITL, uploaded, flown, broken.

Everything goes through the commands an operator types (wow stage, wow console --send, wow fault, wow
report) against the real stack: services, Mosquitto with its ACL, Redis, and eight SITL vessel agents, each
its own process behind its own LTE emulator. During the show one vessel's receiver clock is skewed (the
shore must flag stale-clock within 2 s), one vessel's link is cut for 60 s (it must keep flying and come
back), one is darkened by the operator, and then the whole fleet is aborted.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import uuid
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
    CommandReport,
    PreflightReport,
    SimJob,
    StartReport,
    ToStartReport,
    UploadReport,
)
from wow_proto.telemetry import VesselFault, VesselMode
from wow_proto.timebase import gps_from_unix

from tests.support.campaign import figure
from tests.support.projects import project
from tests.support.stack import wow_up

# 15 min on a quiet machine is plenty (about 4); a slow shared one has taken 13 and more.
pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.realtime, pytest.mark.timeout(1800)]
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
    assert done.returncode == 0, f"wow {' '.join(args)}: {done.stderr[-2000:]} {done.stdout[-1500:]}"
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
        "--json",
        "--send",
        line,
        timeout_s=timeout_s,
    )
    return model.model_validate_json(out)


def telemetry(data: Path, path: str, model: type[M]) -> M:
    found = read_stack(data)
    assert found is not None
    viewer = {"Authorization": f"Bearer {found[1].viewer_token}"}  # reads need a token; a viewer's will do
    resp = httpx.get(f"{found[0].urls['telemetry']}{path}", timeout=10, headers=viewer)
    return model.model_validate_json(resp.content)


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
    phase = _phases()
    until("every vessel online", lambda: len(telemetry(data, "/v1/fleet", FleetView).vessels) == VESSELS, 60)
    phase("online")
    content_hash = (
        wow(data, "stage", "--data-dir", str(data), "--vessels", str(VESSELS)).strip().splitlines()[-1]
    )

    phase("staged")
    # Preflight refuses a show that has not flown in SITL, before anything else.
    job = console(data, f"sim {content_hash} lake-moderate", SimJob, timeout_s=600)
    assert job.state == "done" and job.result is not None and job.result.passed, job
    closest, limit = job.result.min_separation_m, job.result.min_separation_limit_m
    assert job.result.vessels == VESSELS and closest is not None and closest >= limit

    phase("validated in SITL")
    upload = console(data, f"upload {content_hash}", UploadReport)
    assert upload.ok and {v.show_hash for v in upload.vessels} == {content_hash}
    slot_of = {v.vessel_id: v.slot_id for v in upload.vessels}
    transit = console(data, f"to-start {content_hash} 0.8", ToStartReport)
    assert sorted(transit.accepted) == sorted(slot_of)

    phase("uploaded, sent to start")
    wait_s = transit.arrive_gps_time_s - _gps_now() + 60
    assert console(data, f"preflight {content_hash} {wait_s:.0f}", PreflightReport, timeout_s=wait_s + 60).ok
    phase("preflight")
    start = console(data, f"start {content_hash} 5", StartReport)
    assert sorted(start.accepted) == sorted(slot_of)
    until("the show to start", lambda: _gps_now() > start.start_gps_time_s + 2, 30)
    running = telemetry(data, "/v1/fleet", FleetView)
    assert all(v.telemetry is not None and v.telemetry.mode is VesselMode.RUNNING for v in running.vessels)

    phase("started")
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

    phase("clock skew flagged")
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
    record = console(data, f"lights-off {dark}", CommandReport)
    assert [(o.vessel_id, o.state) for o in record.outcomes] == [(dark, "acked")]
    assert record.acks[-1].result.value == "completed"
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

    phase("link cut and back")
    # kill -9 of every part of the shore, and of one boat's agent, while the show runs.
    victim = "vessel-07"
    _kill_everything_once(data, victim=victim)

    phase("kills")
    # Abort, for the whole fleet: every boat answers for itself.
    aborted = console(data, "abort all", CommandReport)
    assert {o.vessel_id for o in aborted.outcomes} == set(slot_of)
    # The restarted agent came back idle (its show was in the memory that died): it holds still, and says
    # so when told to abort; every other boat aborts.
    until(
        "every vessel aborted",
        lambda: all(
            v.telemetry is not None
            and v.telemetry.mode is (VesselMode.IDLE if v.vessel_id == victim else VesselMode.ABORTED)
            for v in telemetry(data, "/v1/fleet", FleetView).vessels
        ),
        10,
    )
    states = {o.vessel_id: o.state for o in aborted.outcomes}
    assert states.pop(victim) in ("acked", "rejected") and set(states.values()) == {"acked"}, aborted.outcomes

    phase("aborted")
    report = RunReport.model_validate_json(wow(data, "report", "--data-dir", str(data), "--json"))
    assert set(report.vessels) == set(slot_of)
    assert all(s.samples > 100 for v, s in report.vessels.items() if v != victim)  # it left the show
    assert (
        report.min_separation_m is not None and report.min_separation_m >= job.result.min_separation_limit_m
    )
    raised = {(r.alert.vessel_id, r.alert.flag) for r in report.flags_raised}
    assert {(skewed, AlertFlag.STALE_CLOCK), (cut, AlertFlag.STALE_TELEMETRY)} <= raised
    print(report.model_dump_json(indent=2))  # the run's report, in the CI log


KILLED = ("redis", "mqtt", "audio", "planner", "showstore", "telemetry", "operator")


def _pid_of(data: Path, pattern: str) -> int:
    """The `wow up` child whose command line contains pattern."""
    parent = json.loads((data / "stack.json").read_text())["pid"]
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            line = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if ppid == parent and pattern in line:
            return int(entry.name)
    raise AssertionError(f"no child of wow up matches {pattern!r}")


def _patterns() -> dict[str, str]:
    return {"redis": "redis-server", "mqtt": "mosquitto", **{n: f"-m wow_{n}" for n in KILLED[2:]}}


def _stack_ready(data: Path) -> bool:
    found = read_stack(data)
    assert found is not None
    urls = found[0].urls
    try:
        return all(httpx.get(f"{urls[name]}/readyz", timeout=2).status_code == 200 for name in KILLED[2:])
    except httpx.HTTPError:
        return False


def _acknowledged_projects(data: Path, n: int) -> list[str]:
    found = read_stack(data)
    assert found is not None
    info, creds = found
    urls = info.urls
    auth = {"Authorization": f"Bearer {creds.author_token}"}
    ids = []
    for i in range(n):
        doc = project(2, 10.0).model_dump(mode="json") | {"name": f"kept {i}", "id": str(uuid.uuid4())}
        resp = httpx.post(f"{urls['showstore']}/v1/projects", json=doc, headers=auth, timeout=10)
        if resp.status_code == 201:
            ids.append(doc["id"])
    return ids


def _kill_everything_once(data: Path, victim: str) -> None:
    """kill -9 each shore process in turn, and one vessel agent: the stack comes back each time, every
    acknowledged write is still there, the other boats keep flying and no command ran twice."""
    found = read_stack(data)
    assert found is not None
    info, creds = found
    urls = info.urls
    written = _acknowledged_projects(data, 20)
    assert len(written) == 20
    killed = 0
    for name, pattern in _patterns().items():
        os.kill(_pid_of(data, pattern), signal.SIGKILL)
        killed += 1
        time.sleep(0.5)
        until(f"the stack back after {name} was killed", lambda: _stack_ready(data), 90, every_s=0.5)
        written += _acknowledged_projects(data, 3)
    os.kill(_pid_of(data, f"vessels/{victim}/agent.toml"), signal.SIGKILL)
    killed_at = _gps_now()
    killed += 1
    until(f"{victim} back online", lambda: _back_since(view(data, victim), killed_at + 0.5), 90, every_s=0.5)
    auth = {"Authorization": f"Bearer {creds.viewer_token}"}
    lost = [
        p
        for p in written
        if httpx.get(f"{urls['showstore']}/v1/projects/{p}", headers=auth, timeout=10).status_code != 200
    ]
    fleet = telemetry(data, "/v1/fleet", FleetView)
    # A slow machine can get here after the show's end: a boat that finished it did not leave it.
    flying = [
        v.vessel_id
        for v in fleet.vessels
        if v.telemetry is not None and v.telemetry.mode in (VesselMode.RUNNING, VesselMode.FINISHED)
    ]
    audit = httpx.get(f"{urls['operator']}/v1/audit?limit=10000", headers=auth, timeout=10).json()["entries"]
    done: dict[tuple[str, str], int] = {}
    for e in audit:
        if e["event"] == "ack" and e["result"] == "completed":
            key = (e["who"], e["nonce"])
            done[key] = done.get(key, 0) + 1
    twice = [k for k, n in done.items() if n > 1]
    figure("kill -9 during a show (processes)", killed, 0)
    figure("acknowledged writes across the kills", len(written), len(lost))
    figure("commands completed once", len(done), len(twice))
    assert not lost and not twice
    assert len(flying) >= VESSELS - 1, [
        (v.vessel_id, v.telemetry and v.telemetry.mode) for v in fleet.vessels
    ]


def _back_since(v: VesselView, since_gps_s: float) -> bool:
    """Online again and heard from after a GPS time: the restarted process, not the dead one's last word."""
    online = v.status is not None and v.status.availability == "online"
    return online and v.last_seen_gps_s is not None and v.last_seen_gps_s > since_gps_s


def _phases() -> Callable[[str], None]:
    """Prints how long each step took, so a slow run's CI log says where its time went."""
    last = [time.monotonic()]

    def phase(name: str) -> None:
        now = time.monotonic()
        print(f"\nphase {name}: {now - last[0]:.1f} s", flush=True)
        last[0] = now

    return phase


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
