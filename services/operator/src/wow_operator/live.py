"""The show flow's live state: the last show uploaded, its transit and start, a log of every step's outcome,
and what the operator can do next. Kept in Redis, so a reloaded Studio, a second operator's browser and a
restarted operator service all see the same truth.

The summaries and the next steps are pure (models in, text out); `LiveBook` is the Redis edge.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable

from pydantic import BaseModel
from wow_kit.context import ServiceContext
from wow_proto.fleet import FleetView
from wow_proto.operator import (
    CommandReport,
    FlowStep,
    FlowStepName,
    LiveState,
    NextStep,
    PreflightReport,
    SimJob,
    StartReport,
    ToStartReport,
    UploadReport,
)
from wow_proto.store import SimValidation
from wow_proto.timebase import gps_from_unix

from wow_operator.settings import OperatorSettings

LOG_KEEP = 200
"""Flow steps kept in the log [1]."""


def _names(ids: list[str], limit: int = 12) -> str:
    more = f" and {len(ids) - limit} more" if len(ids) > limit else ""
    return ", ".join(ids[:limit]) + more


def summarise(answer: BaseModel) -> tuple[bool, str]:
    """(went well, one line a person reads) for any answer of the flow."""
    for kind, fn in _SUMMARIES:
        if isinstance(answer, kind):
            return fn(answer)
    return True, type(answer).__name__


def _upload(r: UploadReport) -> tuple[bool, str]:
    held = [v.vessel_id for v in r.vessels if v.ok]
    line = f"show {r.content_hash[:12]} on {len(held)} of {len(r.vessels)} vessels"
    bad = [f"{v.vessel_id}: {v.reason or v.result or 'no answer'}" for v in r.vessels if not v.ok]
    return r.ok, line + (f"; not loaded: {'; '.join(bad[:12])}" if bad else "")


def _sim(job: SimJob) -> tuple[bool, str]:
    res = job.result
    if res is None:
        return False, f"SITL {job.state}: {job.error or 'no verdict'}"
    line = (
        f"SITL {'passed' if res.passed else 'FAILED'} under {res.scenario}: largest deviation "
        f"{res.max_deviation_m:.2f} m, closest approach {res.closest_approach}"
    )
    return res.passed, line + (f" ({'; '.join(res.reasons[:5])})" if res.reasons else "")


def _to_start(r: ToStartReport) -> tuple[bool, str]:
    transit_s = r.arrive_gps_time_s - r.depart_gps_time_s
    line = f"{len(r.accepted)} vessels to the start, arriving in {transit_s:.0f} s"
    return not r.refused, line + (f"; refused: {_names(r.refused)}" if r.refused else "")


def _preflight(r: PreflightReport) -> tuple[bool, str]:
    if r.ok:
        return True, f"preflight passed ({len(r.checks)} checks)"
    bad = [f"{c.vessel_id or 'show'} {c.name}: {c.detail}" for c in r.failures]
    return False, f"preflight failed: {'; '.join(bad[:12])}"


def _start(r: StartReport) -> tuple[bool, str]:
    return True, f"started: {len(r.accepted)} vessels at GPS {r.start_gps_time_s:.1f} s"


def _command(r: CommandReport) -> tuple[bool, str]:
    acked = [o.vessel_id for o in r.outcomes if o.state == "acked"]
    target = r.command.target.vessel_id or "the fleet"
    line = f"{r.command.kind.value} → {target}: {len(acked)} of {len(r.outcomes)} acked"
    others = [
        f"{o.vessel_id} {'no answer' if o.state == 'no_answer' else o.state}"
        + (f" ({o.reason})" if o.reason else "")
        for o in r.outcomes
        if o.state != "acked"
    ]
    return not others, line + (f"; {'; '.join(others[:12])}" if others else "")


_SUMMARIES: list[tuple[type[BaseModel], Callable[[BaseModel], tuple[bool, str]]]] = [
    (UploadReport, _upload),  # type: ignore[list-item]
    (SimJob, _sim),  # type: ignore[list-item]
    (ToStartReport, _to_start),  # type: ignore[list-item]
    (PreflightReport, _preflight),  # type: ignore[list-item]
    (StartReport, _start),  # type: ignore[list-item]
    (CommandReport, _command),  # type: ignore[list-item]
]


def next_steps(content_hash: str | None, sim: SimValidation | None, modes: dict[str, str]) -> list[NextStep]:
    """What can be done now, from the fleet's modes (the vessel agent's mode machine decides what each boat
    accepts, so this follows it rather than guessing)."""
    if content_hash is None:
        return [NextStep(action="upload", label="Compile & upload", why="no show is on the fleet yet")]
    count = Counter(modes.values())
    for mode, steps in _IN_MOTION:
        if count[mode]:
            return steps(count[mode])
    return _before_the_start(sim, count)


def _aborted(n: int) -> list[NextStep]:
    return [
        NextStep(action="rts", label="Return to shore", why=f"{n} vessels aborted: bring them home"),
        NextStep(
            action="reupload",
            label="Upload again",
            why="loading the show again is the only way out of an abort (hold and resume are refused)",
        ),
        NextStep(action="upload", label="Compile & upload", why="or fly an edited show"),
    ]


def _running(_n: int) -> list[NextStep]:
    return [
        NextStep(action="hold", label="Hold", why="the show is running: hold freezes every boat in place"),
        NextStep(action="abort", label="Abort", why="stop the show for good"),
    ]


def _holding(n: int) -> list[NextStep]:
    return [
        NextStep(action="resume", label="Resume", why=f"{n} vessels are holding"),
        NextStep(action="abort", label="Abort", why="stop the show for good"),
        NextStep(action="rts", label="Return to shore", why="bring them home"),
    ]


def _returning(n: int) -> list[NextStep]:
    return [
        NextStep(action="hold", label="Hold", why=f"{n} vessels are on their way home"),
        NextStep(action="abort", label="Abort", why="stop them where they are"),
    ]


def _finished(_n: int) -> list[NextStep]:
    return [
        NextStep(action="rts", label="Return to shore", why="the show is over"),
        NextStep(action="reupload", label="Upload again", why="fly it once more"),
    ]


_IN_MOTION: list[tuple[str, Callable[[int], list[NextStep]]]] = [
    ("aborted", _aborted),  # the first that any vessel is in decides: an abort outranks everything
    ("running", _running),
    ("hold", _holding),
    ("returning", _returning),
    ("finished", _finished),
]


def _before_the_start(sim: SimValidation | None, count: Counter[str]) -> list[NextStep]:
    steps = []
    if sim is None or not sim.passed:
        why = "preflight needs a SITL pass" if sim is None else "the last SITL run failed: fix the show"
        steps.append(NextStep(action="sim", label="Validate in SITL", why=why))
    if count["armed"] and not count["loaded"]:
        why = "armed boats start at the next start time they hear; abort disarms them (then upload again)"
        return [*steps, NextStep(action="abort", label="Abort", why=why)]
    if not count["loaded"]:
        return [*steps, NextStep(action="reupload", label="Upload again", why="no vessel holds the show now")]
    return [
        *steps,
        NextStep(action="to-start", label="To start", why="drive every boat to its first pose"),
        NextStep(action="preflight", label="Preflight", why="check the fleet against the show"),
        NextStep(action="start", label="Start", why="preflight, arm and start after a countdown"),
    ]


def modes_of(fleet: FleetView) -> dict[str, str]:
    out: dict[str, str] = {}
    for v in fleet.vessels:
        mode = v.telemetry.mode if v.telemetry else (v.status.mode if v.status else None)
        if mode is not None:
            out[v.vessel_id] = mode.value
    return out


class LiveBook:
    """The Redis edge: the current show's reports and the log of flow steps."""

    def __init__(self, ctx: ServiceContext, settings: OperatorSettings) -> None:
        self.ctx, self.settings = ctx, settings
        self._state_key = settings.redis_key("live", "state")
        self._log_key = settings.redis_key("live", "log")

    async def note(
        self, step: FlowStepName, ok: bool, summary: str, who: str, at_gps_s: float, content_hash: str | None
    ) -> None:
        entry = FlowStep(
            step=step,
            at_gps_s=at_gps_s,
            ok=ok,
            who=str(who)[:64],
            summary=summary[:2000],
            content_hash=content_hash,
        )
        redis = self.ctx.require_redis()
        async with redis.pipeline(transaction=True) as pipe:
            pipe.lpush(self._log_key, entry.to_json_bytes())
            pipe.ltrim(self._log_key, 0, LOG_KEEP - 1)
            await pipe.execute()

    async def sim_ended(self, job: SimJob) -> None:
        ok, line = summarise(job)
        gps = float(gps_from_unix(self.ctx.clock.wall_s()))
        await self.note("sim", ok, line, "sitl", gps, job.request.content_hash)

    async def remember(self, answer: UploadReport | ToStartReport | StartReport) -> None:
        """The latest upload starts a new flow: its transit and start are cleared with it."""
        redis = self.ctx.require_redis()
        if isinstance(answer, UploadReport):
            await redis.delete(self._state_key)
            await redis.hset(self._state_key, mapping={"content_hash": answer.content_hash})
        field = {UploadReport: "upload", ToStartReport: "to_start", StartReport: "start"}[type(answer)]
        await redis.hset(self._state_key, field, answer.to_json_bytes())

    async def read(self) -> tuple[LiveState, list[FlowStep]]:
        redis = self.ctx.require_redis()
        raw, log = await redis.hgetall(self._state_key), await redis.lrange(self._log_key, 0, LOG_KEEP - 1)
        fields = {(k.decode() if isinstance(k, bytes) else k): v for k, v in raw.items()}
        state = LiveState(
            content_hash=_text(fields.get("content_hash")),
            upload=UploadReport.model_validate_json(fields["upload"]) if "upload" in fields else None,
            to_start=ToStartReport.model_validate_json(fields["to_start"]) if "to_start" in fields else None,
            start=StartReport.model_validate_json(fields["start"]) if "start" in fields else None,
        )
        return state, [FlowStep.model_validate_json(x) for x in log]


def _text(value: bytes | str | None) -> str | None:
    return value.decode() if isinstance(value, bytes) else value
