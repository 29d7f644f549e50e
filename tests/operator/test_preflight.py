"""Preflight, pure: every check on its own, each failing for exactly the reason it names."""

from __future__ import annotations

from datetime import UTC, datetime

import pytest
from wow_operator.preflight import evaluate
from wow_operator.simjobs import verdict
from wow_proto.events import AlertFlag
from wow_proto.examples import EXAMPLE_HASH, sim_validation, telemetry, validation_report
from wow_proto.fleet import FleetView, VesselView
from wow_proto.operator import PreflightLimits, SimJobRequest, VesselUpload
from wow_proto.store import StoredShow
from wow_proto.telemetry import ClockStatus, VesselFault, VesselMode
from wow_vessel.sim.fleet import SimReport, VesselScore

NOW = 1_450_000_100.0
POSES = {"vessel-01": (3.2, -1.5), "vessel-02": (10.0, 0.0)}


def _stored(**update: object) -> StoredShow:
    base = StoredShow(
        content_hash=EXAMPLE_HASH,
        show_id="7f3e9a2c-1b4d-4e8f-9a6b-2c5d7e8f9a0b",
        project_id="0d7c2a0e-2f8b-4c7e-9a3e-5e1f3c9b2a01",
        project_revision=1,
        size_bytes=1000,
        stored_at=datetime(2026, 12, 13, tzinfo=UTC),
        report=validation_report().model_copy(update={"ok": True, "violations": []}),
        sim=sim_validation(),
    )
    return base.model_copy(update=update)


def _view(vid: str, x: float, y: float, **tele: object) -> VesselView:
    t = telemetry()
    state = t.state.model_copy(update={"x_m": x, "y_m": y})
    t = t.model_copy(
        update={
            "vessel_id": vid,
            "state": state,
            "mode": VesselMode.LOADED,
            "show_hash": EXAMPLE_HASH,
            "show_slot": vid,
            "faults": [],
            **tele,
        }
    )
    return VesselView(vessel_id=vid, telemetry=t, last_seen_gps_s=NOW - 0.2)


def _pairs() -> list[VesselUpload]:
    return [VesselUpload(vessel_id=v, slot_id=v, ok=True) for v in POSES]


def _run(views: list[VesselView], stored: StoredShow | None = None) -> dict[tuple[str | None, str], bool]:
    fleet = FleetView(gps_time_s=NOW, vessels=views)
    report = evaluate(stored or _stored(), POSES, _pairs(), fleet, PreflightLimits())
    assert report.ok == all(c.ok for c in report.checks)
    return {(c.vessel_id, c.name): c.ok for c in report.checks}


def _ready() -> list[VesselView]:
    return [_view("vessel-01", 3.2, -1.5), _view("vessel-02", 10.5, 0.2)]


def test_a_ready_fleet_passes_every_check() -> None:
    assert all(_run(_ready()).values())


@pytest.mark.parametrize(
    ("change", "failing"),
    [
        ({"battery": telemetry().battery.model_copy(update={"state_of_charge": 0.3})}, "battery"),
        ({"show_hash": "0" * 64}, "show-hash"),
        ({"show_slot": "vessel-09"}, "show-hash"),
        ({"mode": VesselMode.RUNNING}, "mode"),
        ({"clock": ClockStatus.HOLDOVER}, "clock"),
        ({"faults": [VesselFault.HEADING_UNCONVERGED]}, "faults"),
    ],
)
def test_one_bad_vessel_fails_only_its_own_check(change: dict[str, object], failing: str) -> None:
    views = [_view("vessel-01", 3.2, -1.5, **change), _view("vessel-02", 10.5, 0.2)]
    bad = {k for k, ok in _run(views).items() if not ok}
    assert bad == {("vessel-01", failing)}


def test_far_from_the_start_stale_or_silent_vessels_fail() -> None:
    far = [_view("vessel-01", 9.0, -1.5), _view("vessel-02", 10.5, 0.2)]
    assert {k for k, ok in _run(far).items() if not ok} == {("vessel-01", "position")}
    stale = _ready()
    stale[1] = stale[1].model_copy(update={"flags": [AlertFlag.STALE_CLOCK]})
    assert {k for k, ok in _run(stale).items() if not ok} == {("vessel-02", "clock")}
    silent = _run([_ready()[0]])
    assert silent[("vessel-02", "online")] is False
    old = _ready()
    old[0] = old[0].model_copy(update={"last_seen_gps_s": NOW - 10})
    assert _run(old)[("vessel-01", "online")] is False


def test_a_show_not_flown_in_sitl_or_not_valid_is_refused() -> None:
    assert _run(_ready(), _stored(sim=None))[(None, "show-sim")] is False
    failed = sim_validation().model_copy(
        update={"passed": False, "reasons": ["min separation 0.4 m < 0.75 m"]}
    )
    assert _run(_ready(), _stored(sim=failed))[(None, "show-sim")] is False
    few = sim_validation().model_copy(update={"vessels": 1})
    assert _run(_ready(), _stored(sim=few))[(None, "show-sim")] is False
    invalid = validation_report()
    assert not invalid.ok
    assert _run(_ready(), _stored(report=invalid))[(None, "show-valid")] is False


def _report(max_err: float, min_sep: float | None) -> SimReport:
    score = VesselScore("vessel-01", 0.02, 0.5, max_err, 0)
    return SimReport("calm", 2, 60.0, 0.02, 0.5, max_err, 1.0, 2.0, 10.0, 6.0, min_sep, [score])


def test_the_sitl_verdict_holds_the_report_to_both_limits() -> None:
    req = SimJobRequest(content_hash=EXAMPLE_HASH, max_deviation_m=0.5)
    when = datetime(2026, 12, 13, tzinfo=UTC)
    assert verdict(_report(0.2, 1.0), req, 0.75, when).passed
    too_far = verdict(_report(0.6, 1.0), req, 0.75, when)
    too_close = verdict(_report(0.2, 0.7), req, 0.75, when)
    assert not too_far.passed and "deviation" in too_far.reasons[0]
    assert not too_close.passed and "separation" in too_close.reasons[0]


def test_a_one_vessel_show_has_no_closest_approach_and_is_judged_on_its_deviation() -> None:
    req = SimJobRequest(content_hash=EXAMPLE_HASH, max_deviation_m=0.5)
    when = datetime(2026, 12, 13, tzinfo=UTC)
    alone = verdict(_report(0.2, None), req, 0.75, when)  # what the SITL fleet says of one hull
    assert alone.passed and alone.min_separation_m is None
    assert "none" in alone.closest_approach
    assert type(alone).model_validate_json(alone.model_dump_json()) == alone
    assert not verdict(_report(0.6, None), req, 0.75, when).passed
