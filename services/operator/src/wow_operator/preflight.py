"""Preflight, pure: is this fleet ready to fly this show, now?

Show-wide: the compiler found no violation, the show passed SITL with at least as many vessels as it has
slots, and every slot has a vessel.
Per vessel: online with fresh telemetry, holding this show as its assigned slot, loaded or armed, clock
synced and not flagged stale, near its slot's first pose, battery fine, and no fault that stops a show.
Each check says what it saw, so an operator knows what to fix.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from wow_proto.events import AlertFlag
from wow_proto.fleet import FleetView, VesselView
from wow_proto.operator import PreflightCheck, PreflightLimits, PreflightReport, VesselUpload
from wow_proto.store import StoredShow
from wow_proto.telemetry import ClockStatus, VesselFault, VesselMode

READY_MODES = (VesselMode.LOADED, VesselMode.ARMED)
BLOCKING_FAULTS = (
    VesselFault.GEOFENCE,
    VesselFault.GPS_TIME_INVALID,
    VesselFault.LOW_BATTERY,
    VesselFault.HEADING_UNCONVERGED,
)
"""Faults a vessel must not carry into a show. Darkened is the operator's choice, so it does not block."""


def evaluate(
    stored: StoredShow,
    first_poses: Mapping[str, tuple[float, float]],
    pairs: list[VesselUpload],
    fleet: FleetView,
    limits: PreflightLimits,
) -> PreflightReport:
    """first_poses: slot → (x_m, y_m) [m; local ENU] at show time 0; pairs: the upload's vessel → slot."""
    checks = [_valid_check(stored), _sim_check(stored, len(first_poses)), _slots_check(first_poses, pairs)]
    views = {v.vessel_id: v for v in fleet.vessels}
    for pair in pairs:
        checks += _vessel_checks(
            pair, views.get(pair.vessel_id), first_poses, fleet.gps_time_s, limits, stored
        )
    return PreflightReport(
        content_hash=stored.content_hash,
        ok=all(c.ok for c in checks),
        checked_at_gps_s=fleet.gps_time_s,
        checks=checks,
    )


def _valid_check(stored: StoredShow) -> PreflightCheck:
    r = stored.report
    if r is None:
        return PreflightCheck(name="show-valid", ok=False, detail="the show has no validation report")
    if not r.ok:
        first = r.violations[0].message if r.violations else "not valid"
        return PreflightCheck(
            name="show-valid", ok=False, detail=f"{len(r.violations)} violations, first: {first}"
        )
    return PreflightCheck(name="show-valid", ok=True, detail="no violations")


def _sim_check(stored: StoredShow, slots: int) -> PreflightCheck:
    sim = stored.sim
    if sim is None:
        return PreflightCheck(name="show-sim", ok=False, detail="the show has not been flown in SITL")
    if not sim.passed:
        return PreflightCheck(name="show-sim", ok=False, detail="SITL failed: " + "; ".join(sim.reasons))
    if sim.vessels < slots:
        return PreflightCheck(
            name="show-sim", ok=False, detail=f"SITL flew {sim.vessels} of the show's {slots} vessels"
        )
    return PreflightCheck(
        name="show-sim",
        ok=True,
        detail=f"passed SITL ({sim.scenario}): max deviation {sim.max_deviation_m:.2f} m, "
        f"min separation {sim.closest_approach}",
    )


def _slots_check(first_poses: Mapping[str, object], pairs: list[VesselUpload]) -> PreflightCheck:
    missing = sorted(set(first_poses) - {p.slot_id for p in pairs})
    if missing:
        return PreflightCheck(name="slots", ok=False, detail=f"no vessel for slots {', '.join(missing[:20])}")
    return PreflightCheck(name="slots", ok=True, detail=f"all {len(first_poses)} slots have a vessel")


def _vessel_checks(
    pair: VesselUpload,
    view: VesselView | None,
    first_poses: Mapping[str, tuple[float, float]],
    now_gps_s: float,
    limits: PreflightLimits,
    stored: StoredShow,
) -> list[PreflightCheck]:
    vid = pair.vessel_id

    def check(name: str, ok: bool, detail: str) -> PreflightCheck:
        return PreflightCheck(name=name, vessel_id=vid, ok=ok, detail=detail)

    t = view.telemetry if view is not None else None
    if view is None or t is None or view.last_seen_gps_s is None:
        return [check("online", False, "no telemetry heard")]
    age = now_gps_s - view.last_seen_gps_s
    online = (
        view.status is None or view.status.availability == "online"
    ) and age <= limits.max_telemetry_age_s
    x0, y0 = first_poses.get(pair.slot_id, (math.nan, math.nan))
    off = math.hypot(t.state.x_m - x0, t.state.y_m - y0)
    blocking = sorted(f.value for f in t.faults if f in BLOCKING_FAULTS)
    stale = AlertFlag.STALE_CLOCK in view.flags
    return [
        check("online", online, f"last sample {age:.1f} s ago"),
        check(
            "show-hash",
            t.show_hash == stored.content_hash and t.show_slot == pair.slot_id,
            f"holds {(t.show_hash or 'nothing')[:12]} as slot {t.show_slot}",
        ),
        check("mode", t.mode in READY_MODES, f"mode {t.mode.value}"),
        check(
            "clock",
            t.clock is ClockStatus.SYNCED and not stale,
            f"clock {t.clock.value}" + (", flagged stale against the fleet" if stale else ""),
        ),
        check("position", off <= limits.start_tolerance_m, f"{off:.2f} m from the first pose"),
        check(
            "battery",
            t.battery.state_of_charge >= limits.min_battery_soc,
            f"state of charge {t.battery.state_of_charge:.0%}",
        ),
        check("faults", not blocking, "none" if not blocking else ", ".join(blocking)),
    ]
