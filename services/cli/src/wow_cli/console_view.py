"""How the console shows an answer to a person: a table per vessel, failures first, every refusal with its
reason. Scripts get the proto model as JSON instead (``--json``); nothing here is parsed by a machine.

Each renderer is pure: a model in, rich renderables out, so tests read the text without a terminal.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

from pydantic import BaseModel
from rich.console import Group, RenderableType
from rich.table import Table
from rich.text import Text
from wow_proto.fleet import AlertRecord, RunReport
from wow_proto.operator import (
    CommandReport,
    PreflightReport,
    SimJob,
    StartReport,
    ToStartReport,
    UploadReport,
)

_STATE_STYLE = {"acked": "green", "rejected": "red", "failed": "red", "no_answer": "yellow"}


def command_view(r: CommandReport) -> RenderableType:
    """'abort → fleet: 3 of 4 acked' and one row per targeted vessel: its answer, or "no answer"."""
    outcomes = r.outcomes
    acked = sum(o.state == "acked" for o in outcomes)
    target = r.command.target.vessel_id or "the fleet"
    head = f"{r.command.kind.value} → {target} (seq {r.command.seq}): {acked} of {len(outcomes)} acked"
    if r.delivered is False:
        head += "; the broker did not take it"
    table = Table("vessel", "answer", "result", "reason")
    for o in sorted(outcomes, key=lambda o: (o.state == "acked", o.vessel_id)):
        answer = "no answer" if o.state == "no_answer" else o.state
        table.add_row(
            o.vessel_id,
            Text(answer, style=_STATE_STYLE[o.state]),
            o.result.value if o.result else "—",
            o.reason or "",
        )
    if not outcomes:
        table.add_row("—", Text("no vessel was online to send it to", style="yellow"), "", "")
    return Group(Text(head), table)


def upload_view(r: UploadReport) -> RenderableType:
    head = f"upload {r.content_hash[:12]}: {'every vessel holds it' if r.ok else 'NOT on every vessel'}"
    table = Table("vessel", "slot", "holds show", "result", "reason")
    for v in sorted(r.vessels, key=lambda v: (v.ok, v.vessel_id)):
        table.add_row(v.vessel_id, v.slot_id, _yes(v.ok), v.result or "no answer", v.reason or "")
    return Group(Text(head), table)


def preflight_view(r: PreflightReport) -> RenderableType:
    head = f"preflight {r.content_hash[:12]}: {'PASS' if r.ok else f'FAIL ({len(r.failures)} checks)'}"
    table = Table("check", "vessel", "ok", "detail")
    for c in sorted(r.checks, key=lambda c: (c.ok, c.name, c.vessel_id or "")):
        table.add_row(c.name, c.vessel_id or "show", _yes(c.ok), c.detail)
    return Group(Text(head), table)


def start_view(r: StartReport) -> RenderableType:
    missing = sorted(set(r.armed) - set(r.accepted))
    lines = [
        f"start {r.content_hash[:12]} at GPS {r.start_gps_time_s:.1f} s, in {r.countdown_s:.0f} s",
        f"  armed: {_names(r.armed)}",
        f"  accepted the start time: {_names(r.accepted)}",
    ]
    if missing:
        lines.append(f"  armed but did not accept the start time: {_names(missing)}")
    return Group(Text("\n".join(lines)), preflight_view(r.preflight))


def to_start_view(r: ToStartReport) -> RenderableType:
    lines = [
        f"to start {r.content_hash[:12]}: depart GPS {r.depart_gps_time_s:.1f} s, arrive GPS "
        f"{r.arrive_gps_time_s:.1f} s (longest transit {r.longest_m:.1f} m)",
        f"  accepted: {_names(r.accepted)}",
    ]
    if r.refused:
        lines.append(f"  refused: {_names(r.refused)}")
    return Text("\n".join(lines))


def sim_view(job: SimJob) -> RenderableType:
    res = job.result
    if res is None:
        return Text(f"SITL job {job.job_id}: {job.state}" + (f" ({job.error})" if job.error else ""))
    verdict = "PASSED" if res.passed else "FAILED"
    lines = [
        f"SITL {job.request.content_hash[:12]} under {res.scenario}: {verdict} "
        f"({res.vessels} vessels, {res.show_s:.0f} s of show in {res.wall_s:.0f} s)",
        f"  position RMSE {res.pos_rmse_m * 100:.1f} cm, heading RMSE {res.heading_rmse_deg:.2f}°",
        f"  largest deviation {res.max_deviation_m * 100:.1f} cm "
        f"(limit {res.max_deviation_limit_m * 100:.0f} cm)",
        f"  closest approach {res.closest_approach} (limit {res.min_separation_limit_m:.2f} m)",
        *(f"  - {reason}" for reason in res.reasons),
    ]
    return Text("\n".join(lines))


@dataclass(frozen=True)
class FlagGroup:
    flag: str
    vessel_id: str
    raised: int
    first_gps_s: float
    last_gps_s: float


def group_flags(records: Iterable[AlertRecord]) -> list[FlagGroup]:
    """The flags raised, one row per (flag, vessel): how often, first and last, so 80 raises read as a few
    rows."""
    groups: dict[tuple[str, str], list[float]] = {}
    for rec in records:
        if rec.alert.active:
            groups.setdefault((rec.alert.flag.value, rec.alert.vessel_id), []).append(rec.at_gps_s)
    return [
        FlagGroup(flag, vid, len(times), min(times), max(times))
        for (flag, vid), times in sorted(groups.items())
    ]


def report_view(r: RunReport) -> RenderableType:
    sep = "—" if r.min_separation_m is None else f"{r.min_separation_m:.2f} m"
    head = (
        f"show {r.content_hash[:12] if r.content_hash else '—'}: largest deviation "
        f"{r.max_deviation_m * 100:.1f} cm, ground-truth closest approach {sep}"
    )
    scores = Table("vessel", "RMSE", "largest", "samples")
    for vid, s in sorted(r.vessels.items()):
        scores.add_row(vid, f"{s.pos_rmse_m * 100:.1f} cm", f"{s.max_pos_m * 100:.1f} cm", str(s.samples))
    groups = group_flags(r.flags_raised)
    if not groups:
        return Group(Text(head), scores, Text("no flags raised"))
    flags = Table("flag", "vessel", "raised", "first (GPS s)", "last (GPS s)")
    for g in groups:
        flags.add_row(g.flag, g.vessel_id, str(g.raised), f"{g.first_gps_s:.1f}", f"{g.last_gps_s:.1f}")
    return Group(Text(head), scores, Text("flags raised"), flags)


def _yes(ok: bool) -> Text:
    return Text("yes", style="green") if ok else Text("NO", style="red")


def _names(ids: Iterable[str]) -> str:
    names = list(ids)
    return ", ".join(names) if names else "none"


_VIEWS: dict[type[BaseModel], Callable[[BaseModel], RenderableType]] = {
    CommandReport: command_view,  # type: ignore[dict-item]
    UploadReport: upload_view,  # type: ignore[dict-item]
    PreflightReport: preflight_view,  # type: ignore[dict-item]
    StartReport: start_view,  # type: ignore[dict-item]
    ToStartReport: to_start_view,  # type: ignore[dict-item]
    SimJob: sim_view,  # type: ignore[dict-item]
    RunReport: report_view,  # type: ignore[dict-item]
}


def view(answer: BaseModel) -> RenderableType:
    """The person's view of any answer the console can get."""
    for kind, render in _VIEWS.items():
        if isinstance(answer, kind):
            return render(answer)
    return Text(answer.model_dump_json(indent=2))
