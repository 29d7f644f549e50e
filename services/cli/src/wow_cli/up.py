"""``wow up``: the whole shore stack on one machine."""

from __future__ import annotations

import signal
import sys
import time
from pathlib import Path
from types import FrameType

from rich.console import Console
from rich.table import Table

from wow_cli.stack.acl import OPERATOR_USER
from wow_cli.stack.info import STACK_FILE, write_stack_info
from wow_cli.stack.plan import StackPlan, UpOptions, plan_stack
from wow_cli.stack.supervisor import StartError, Supervisor

console = Console(stderr=True)


class _StopRequestedError(Exception):
    pass


def _raise_stop(_sig: int, _frame: FrameType | None) -> None:
    """The first Ctrl-C or SIGTERM stops the stack. It disarms both at once: a second one (a wrapper such
    as make or timeout forwards the signal its child already got) would otherwise land in the clean stop
    before its `finally` has come to ignoring them, and end it with a traceback and children left up."""
    _ignore_stop_signals()
    raise _StopRequestedError


def _ignore_stop_signals() -> None:
    # A no-op handler, not SIG_IGN: a signal already pending when the handler changes then finds a
    # handler to run, and CPython prints no "ignored due to race condition" traceback for it.
    signal.signal(signal.SIGINT, _already_stopping)
    signal.signal(signal.SIGTERM, _already_stopping)


def _already_stopping(_sig: int, _frame: FrameType | None) -> None:
    """Ctrl-C or SIGTERM during the clean stop: it is under way."""


def default_web_dir() -> Path | None:
    """web/dist of the checkout this package was installed from, when it has been built."""
    here = Path(__file__).resolve()
    for parent in here.parents:
        candidate = parent / "web" / "dist"
        if (candidate / "index.html").exists():
            return candidate
    return None


def studio_link(studio_url: str, api_token: str) -> str:
    """The Studio URL that signs the browser in: the token rides in the fragment, which is never sent to a
    server or written to an access log; the Studio keeps it and strips it from the address bar."""
    return f"{studio_url}#token={api_token}"


def print_banner(plan: StackPlan, elapsed_s: float) -> None:
    assert plan.creds is not None
    table = Table(title=f"Way of Water is up ({elapsed_s:.1f} s)", show_header=False)
    for name, url in plan.urls.items():
        table.add_row(name, url)
    table.add_row("broker", plan.broker_flavour)
    table.add_row("redis", f"{plan.redis_url} ({plan.redis_flavour})")
    table.add_row("API token (operator)", plan.creds.api_token)
    table.add_row("author token (Studio)", plan.creds.author_token)
    table.add_row("viewer token (read-only)", plan.creds.viewer_token)
    table.add_row("operator MQTT user", f"{OPERATOR_USER} / {plan.creds.operator_password}")
    console.print(table)
    # Outside the table, so the terminal never truncates the link.
    console.print(
        f"Open the Studio: {studio_link(plan.urls['studio'], plan.creds.api_token)}",
        soft_wrap=True,
        highlight=False,
    )
    console.print(
        f"For authors (no fleet control): {studio_link(plan.urls['studio'], plan.creds.author_token)}",
        soft_wrap=True,
        highlight=False,
    )
    console.print("Ctrl-C stops everything.")


READY_TIMEOUT_S = 180.0
"""Default readiness wait: a cold start of every service on a 2-core machine, imports and all, with room."""


def run_up(opts: UpOptions, ready_timeout_s: float = READY_TIMEOUT_S) -> int:
    started = time.monotonic()
    plan = plan_stack(opts)
    sup = Supervisor()
    signal.signal(signal.SIGTERM, _raise_stop)
    signal.signal(signal.SIGINT, _raise_stop)
    try:
        for spec in plan.infra:
            sup.start(spec)
        sup.wait_ready(plan.infra, ready_timeout_s, on_wait=_say)
        for spec in plan.services:
            sup.start(spec)
        sup.wait_ready(plan.services, ready_timeout_s, on_wait=_say)
        write_stack_info(opts.data_dir.resolve(), plan.urls)
        print_banner(plan, time.monotonic() - started)
        sys.stdout.write(f"WOW_READY {plan.urls['studio']}\n")
        sys.stdout.flush()
        return _watch(sup)
    except StartError as exc:
        console.print(f"[red]start failed:[/red] {exc}")
        return 1
    except _StopRequestedError:
        return 0
    finally:
        # A Ctrl-C (or the SIGTERM a wrapper forwards) must not interrupt the clean stop.
        _ignore_stop_signals()
        console.print("stopping …")
        (opts.data_dir.resolve() / STACK_FILE).unlink(missing_ok=True)
        sup.stop_all()
        plan.close()
        console.print("stopped.")


def _say(message: str) -> None:
    console.print(message, highlight=False)


def _watch(sup: Supervisor) -> int:
    """Keep the stack up until told to stop: a child that dies is restarted (with backoff), never the
    reason to stop the rest."""
    while True:
        time.sleep(0.5)
        for event in sup.tend():
            console.print(f"[yellow]{event}[/yellow]", highlight=False)
