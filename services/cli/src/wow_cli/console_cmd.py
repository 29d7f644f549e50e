"""``wow console``: the fleet live in a terminal, and the whole show flow typed at a prompt or scripted.

It talks to the operator service, which signs, numbers, sends and audits every command, and to the
telemetry service for the fleet's state, so a console can never send an unsigned or unaudited command.
Every body it sends and every answer it reads is a proto model.

    wow console                                     # the table, then a prompt: "lights-off vessel-03"
    wow console --send "lights-off vessel-03"       # scripted: one line, prints the answer as JSON, exits
    wow console --send "start <hash> 15" --yes      # lines that move boats ask first; --yes answers for you
"""

from __future__ import annotations

import shlex
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, TypeVar

import httpx
import typer
from pydantic import BaseModel, TypeAdapter
from wow_proto.commands import CommandArgs
from wow_proto.fleet import FleetView, RunReport
from wow_proto.operator import (
    CommandReport,
    CommandRequest,
    PreflightReport,
    PreflightRequest,
    SimJob,
    SimJobRequest,
    StartReport,
    StartRequest,
    ToStartReport,
    ToStartRequest,
    UploadReport,
    UploadRequest,
)

from wow_cli.stack.info import api_token, service_url

M = TypeVar("M", bound=BaseModel)
COMMANDS = {
    "hold": "hold",
    "resume": "resume",
    "abort": "abort",
    "rts": "return_to_shore",
    "return-to-shore": "return_to_shore",
    "lights-off": "lights_off",
    "lights-on": "lights_on",
}
CONFIRM = {"abort", "rts", "return-to-shore", "lights-off", "start", "upload", "to-start"}
"""Lines that act on boats: an operator confirms them first."""
HELP = (
    "vessel commands: "
    + ", ".join(sorted(COMMANDS))
    + " — each followed by a vessel id or 'all'.  show flow: sim HASH [SCENARIO], upload HASH, "
    "to-start HASH [SPEED_MPS], preflight HASH, start HASH [COUNTDOWN_S], report, watch [SECONDS].  "
    "quit to leave"
)
_ARGS: TypeAdapter[CommandArgs] = TypeAdapter(CommandArgs)


class ConsoleError(ValueError):
    """A line the console cannot turn into an action."""


@dataclass(frozen=True)
class Line:
    verb: str
    words: tuple[str, ...]

    @property
    def needs_confirmation(self) -> bool:
        return self.verb in CONFIRM


def parse(line: str) -> Line:
    words = tuple(shlex.split(line))
    if not words:
        raise ConsoleError(HELP)
    verb, rest = words[0], words[1:]
    if verb in COMMANDS and len(rest) == 1:
        return Line(verb, rest)
    if verb in ("upload", "preflight") and len(rest) == 1:
        return Line(verb, rest)
    if verb in ("sim", "start", "to-start") and len(rest) in (1, 2):
        return Line(verb, rest)
    if verb in ("report", "watch") and len(rest) <= 1:
        return Line(verb, rest)
    raise ConsoleError(HELP)


def command_request(line: Line) -> CommandRequest:
    """'lights-off vessel-03' → one vessel; 'abort all' → the fleet."""
    target = line.words[0]
    return CommandRequest(
        vessel_id=None if target == "all" else target,
        args=_ARGS.validate_python({"kind": COMMANDS[line.verb]}),
    )


def rows(fleet: FleetView) -> list[list[str]]:
    """One row per vessel for the table: id, mode, deviation, RMSE, battery, flags."""
    out = []
    for v in fleet.vessels:
        t, dev, score = v.telemetry, v.deviation, v.score
        out.append(
            [
                v.vessel_id,
                t.mode.value if t else "—",
                f"{dev.position_m * 100:.1f} cm" if dev else "—",
                f"{score.pos_rmse_m * 100:.1f} cm" if score else "—",
                f"{t.battery.state_of_charge * 100:.0f} %" if t else "—",
                ", ".join(f.value for f in v.flags) or "ok",
            ]
        )
    return out


class Desk:
    """The console's side of the operator and telemetry REST surfaces."""

    def __init__(self, client: httpx.Client, operator_url: str, telemetry_url: str, wait_s: float) -> None:
        self.client, self.op, self.tele, self.wait_s = client, operator_url, telemetry_url, wait_s

    def _call(
        self, method: str, url: str, model: type[M], body: BaseModel | None = None, **params: float
    ) -> M:
        resp = self.client.request(
            method,
            url,
            params=params or None,
            content=body.model_dump_json() if body is not None else None,
            headers={"Content-Type": "application/json"},
        )
        if resp.status_code >= 400:
            raise ConsoleError(f"refused ({resp.status_code}): {resp.text}")
        return model.model_validate_json(resp.content)

    def run(self, line: Line) -> BaseModel:
        if line.verb in COMMANDS:
            return self._call(
                "POST", f"{self.op}/v1/commands", CommandReport, command_request(line), wait_s=self.wait_s
            )
        return _FLOW[line.verb](self, line)

    def sim(self, line: Line) -> SimJob:
        scenario = line.words[1] if len(line.words) > 1 else "lake-moderate"
        job = self._call(
            "POST",
            f"{self.op}/v1/sim-jobs",
            SimJob,
            SimJobRequest(content_hash=line.words[0], scenario=scenario),
        )
        while job.state in ("queued", "running"):
            job = self._call("GET", f"{self.op}/v1/sim-jobs/{job.job_id}", SimJob, wait_s=30.0)
        return job

    def upload(self, line: Line) -> UploadReport:
        return self._call(
            "POST", f"{self.op}/v1/upload", UploadReport, UploadRequest(content_hash=line.words[0])
        )

    def to_start(self, line: Line) -> ToStartReport:
        speed = float(line.words[1]) if len(line.words) > 1 else 0.3
        req = ToStartRequest(content_hash=line.words[0], max_speed_mps=speed)
        return self._call("POST", f"{self.op}/v1/to-start", ToStartReport, req)

    def preflight(self, line: Line) -> PreflightReport:
        return self._call(
            "POST", f"{self.op}/v1/preflight", PreflightReport, PreflightRequest(content_hash=line.words[0])
        )

    def start(self, line: Line) -> StartReport:
        countdown = float(line.words[1]) if len(line.words) > 1 else 10.0
        req = StartRequest(content_hash=line.words[0], countdown_s=countdown)
        return self._call("POST", f"{self.op}/v1/start", StartReport, req)

    def report(self, _line: Line) -> RunReport:
        return self._call("GET", f"{self.tele}/v1/report", RunReport)

    def fleet(self) -> FleetView:
        return self._call("GET", f"{self.tele}/v1/fleet", FleetView)


_FLOW: dict[str, Callable[[Desk, Line], BaseModel]] = {
    "sim": Desk.sim,
    "upload": Desk.upload,
    "to-start": Desk.to_start,
    "preflight": Desk.preflight,
    "start": Desk.start,
    "report": Desk.report,
}


def console(
    data_dir: Annotated[Path, typer.Option(help="A `wow up` data directory: its URLs and token")] = Path(
        ".wow"
    ),
    operator_url: Annotated[str | None, typer.Option(envvar="WOW_OPERATOR_URL")] = None,
    telemetry_url: Annotated[str | None, typer.Option(envvar="WOW_TELEMETRY_URL")] = None,
    token: Annotated[str | None, typer.Option(envvar="WOW_API_TOKEN", help="The stack's API token")] = None,
    send: Annotated[str | None, typer.Option(help="Run one line and exit (scripted use)")] = None,
    yes: Annotated[bool, typer.Option(help="Confirm lines that act on boats without asking")] = False,
    wait_s: Annotated[float, typer.Option(help="How long to wait for acks [s]")] = 3.0,
) -> None:
    """The operator's console: live fleet status, vessel commands and the show flow."""
    op = operator_url or service_url(data_dir, "operator", "http://127.0.0.1:8705")
    tele = telemetry_url or service_url(data_dir, "telemetry", "http://127.0.0.1:8704")
    token = token if token is not None else api_token(data_dir)
    headers = {"Authorization": f"Bearer {token}"} if token else {}
    with httpx.Client(timeout=httpx.Timeout(10, read=120), headers=headers) as client:
        desk = Desk(client, op.rstrip("/"), tele.rstrip("/"), wait_s)
        if send is not None:
            raise typer.Exit(_one(desk, send, yes))
        _interactive(desk)


def _one(desk: Desk, text: str, yes: bool) -> int:
    try:
        line = parse(text)
        if line.verb == "watch":
            _watch(desk, float(line.words[0]) if line.words else 10.0)
            return 0
        if line.needs_confirmation and not yes:
            typer.echo(f"{text!r} acts on boats: confirm with --yes", err=True)
            return 2
        answer = desk.run(line)
    except ConsoleError as exc:
        typer.echo(str(exc), err=True)
        return 2 if str(exc) == HELP else 1
    except httpx.HTTPError as exc:
        typer.echo(f"unreachable: {exc}", err=True)
        return 1
    typer.echo(answer.model_dump_json())
    return 0


def _table(desk: Desk):  # type: ignore[no-untyped-def]
    from rich.table import Table

    try:
        fleet = desk.fleet()
    except (ConsoleError, httpx.HTTPError) as exc:
        return f"[red]telemetry unreachable: {exc}[/red]"
    title = time.strftime("fleet at %H:%M:%S")
    if fleet.active_show is not None:
        t_show = fleet.gps_time_s - fleet.active_show.start_gps_time_s
        title += f"  ·  show {fleet.active_show.content_hash[:12]} at {t_show:+.1f} s"
    table = Table("vessel", "mode", "deviation", "RMSE", "battery", "flags", title=title)
    for row in rows(fleet):
        table.add_row(*row, style="red" if row[-1] != "ok" else None)
    return table


def _watch(desk: Desk, seconds: float) -> None:
    """The table refreshed twice a second (a countdown shows as a negative show time); Ctrl-C leaves."""
    from rich.live import Live

    end = time.monotonic() + seconds
    with Live(_table(desk), refresh_per_second=2) as live:
        try:
            while time.monotonic() < end:
                time.sleep(0.5)
                live.update(_table(desk))
        except KeyboardInterrupt:
            pass


def _interactive(desk: Desk) -> None:
    from rich.console import Console

    out = Console()
    out.print(HELP)
    while True:
        out.print(_table(desk))
        text = out.input("[bold]wow>[/bold] ").strip()
        if text in ("quit", "exit"):
            return
        if not text:
            continue
        try:
            line = parse(text)
        except ConsoleError as exc:
            out.print(str(exc))
            continue
        if line.needs_confirmation and out.input(f"{text!r} acts on boats. Type yes: ").strip() != "yes":
            out.print("not sent")
            continue
        _one(desk, text, yes=True)
