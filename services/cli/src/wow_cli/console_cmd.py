"""``wow console``: the fleet live in a terminal, and commands typed at a prompt or given as arguments.

It talks to the operator service, which signs, numbers, sends and audits every command, and to the
telemetry service for the fleet's state, so a console can never send an unsigned or unaudited command.

    wow console                                     # live table; type "lights-off vessel-03", "abort all", …
    wow console --send "lights-off vessel-03"       # scripted: one command, prints its acks, exits
"""

from __future__ import annotations

import json
import shlex
import time
from typing import Annotated, Any

import httpx
import typer

COMMANDS = {
    "hold": "hold",
    "resume": "resume",
    "abort": "abort",
    "rts": "return_to_shore",
    "return-to-shore": "return_to_shore",
    "lights-off": "lights_off",
    "lights-on": "lights_on",
}
HELP = "commands: " + ", ".join(sorted(COMMANDS)) + " — each followed by a vessel id or 'all'; quit to leave"


class ConsoleError(ValueError):
    """A line the console cannot turn into a command."""


def parse(line: str) -> dict[str, Any]:
    """'lights-off vessel-03' → a CommandRequest body; 'abort all' → the fleet."""
    words = shlex.split(line)
    if len(words) != 2 or words[0] not in COMMANDS:
        raise ConsoleError(HELP)
    verb, target = words
    body: dict[str, Any] = {"args": {"kind": COMMANDS[verb]}}
    if target != "all":
        body["vessel_id"] = target
    return body


def rows(fleet: dict[str, Any]) -> list[list[str]]:
    """One row per vessel for the live table: id, mode, deviation, battery, flags."""
    out = []
    for v in fleet.get("vessels", []):
        t = v.get("telemetry") or {}
        dev = v.get("deviation")
        out.append(
            [
                v["vessel_id"],
                str(t.get("mode", "—")),
                f"{dev['position_m'] * 100:.1f} cm" if dev else "—",
                f"{t['battery']['state_of_charge'] * 100:.0f} %" if t else "—",
                ", ".join(v.get("flags", [])) or "ok",
            ]
        )
    return out


def console(
    operator_url: Annotated[str, typer.Option(envvar="WOW_OPERATOR_URL")] = "http://127.0.0.1:8705",
    telemetry_url: Annotated[str, typer.Option(envvar="WOW_TELEMETRY_URL")] = "http://127.0.0.1:8704",
    token: Annotated[str, typer.Option(envvar="WOW_API_TOKEN", help="The stack's API token")] = "",
    send: Annotated[str | None, typer.Option(help="Send one command and exit (scripted use)")] = None,
    wait_s: Annotated[float, typer.Option(help="How long to wait for acks [s]")] = 3.0,
) -> None:
    """The operator's console: live fleet status and commands."""
    headers = {"Authorization": f"Bearer {token}"} if token else {}
    with httpx.Client(timeout=10, headers=headers) as client:
        if send is not None:
            raise typer.Exit(_send(client, operator_url, send, wait_s))
        _interactive(client, operator_url, telemetry_url, wait_s)


def _send(client: httpx.Client, operator_url: str, line: str, wait_s: float) -> int:
    try:
        body = parse(line)
    except ConsoleError as exc:
        typer.echo(str(exc), err=True)
        return 2
    resp = client.post(f"{operator_url}/v1/commands", params={"wait_s": wait_s}, json=body)
    if resp.status_code != 202:
        typer.echo(f"refused ({resp.status_code}): {resp.text}", err=True)
        return 1
    record = resp.json()
    typer.echo(json.dumps({"seq": record["command"]["seq"], "acks": record["acks"]}))
    return 0


def _interactive(client: httpx.Client, operator_url: str, telemetry_url: str, wait_s: float) -> None:
    from rich.console import Console
    from rich.table import Table

    out = Console()
    out.print(HELP)
    while True:
        try:
            fleet = client.get(f"{telemetry_url}/v1/fleet").json()
        except httpx.HTTPError as exc:
            fleet = {"vessels": []}
            out.print(f"[red]telemetry unreachable: {exc}[/red]")
        table = Table(
            "vessel", "mode", "deviation", "battery", "flags", title=time.strftime("fleet at %H:%M:%S")
        )
        for row in rows(fleet):
            table.add_row(*row, style="red" if row[-1] != "ok" else None)
        out.print(table)
        line = out.input("[bold]wow>[/bold] ").strip()
        if line in ("quit", "exit"):
            return
        if line:
            _send(client, operator_url, line, wait_s)
