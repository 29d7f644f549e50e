"""The ``wow`` command line."""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, cast

import typer

from wow_cli.stack.plan import UpOptions

HELP = "Way of Water: fleet choreography tools."
deploy_app = typer.Typer(no_args_is_help=True, help="Deployment artefacts.")
vessel_app = typer.Typer(no_args_is_help=True, help="The vessel agent.")
_FORWARD = {"allow_extra_args": True, "ignore_unknown_options": True, "help_option_names": []}


def _add(app: typer.Typer, name: str, found: object, settings: dict[str, object]) -> None:
    if isinstance(found, typer.Typer):
        app.add_typer(found, name=name)
    else:
        app.command(name, **settings)(cast("Callable[..., None]", found))  # type: ignore[arg-type]


def _lazy(name: str, module: str, attr: str) -> Callable[[typer.Typer], None]:
    """Register what `wow_cli.{module}` names `attr` (a command or a sub-app), importing it only then."""
    return lambda app: _add(app, name, getattr(importlib.import_module(f"wow_cli.{module}"), attr), {})


def _here(name: str, found: object, **settings: object) -> Callable[[typer.Typer], None]:
    """Register a command or sub-app this module defines."""
    return lambda app: _add(app, name, found, settings)


def build(only: str | None = None) -> typer.Typer:
    """The command line; with `only` a command's name, that command alone. Every command imports what it
    needs when it is registered, and together that is seconds (scipy, httpx, the proto models) that
    `wow fault` or one scripted console line would pay on every call."""
    app = typer.Typer(no_args_is_help=True, add_completion=False, help=HELP)
    app.callback()(_root)  # a group even with one command: `wow fault X` keeps its command's name
    wanted = [only] if only in COMMANDS else list(COMMANDS)
    for name in wanted:
        COMMANDS[name](app)
    return app


def _root() -> None:
    pass


def up(
    data_dir: Annotated[Path, typer.Option(help="Where the stack keeps its data")] = Path(".wow"),
    mqtt_url: Annotated[str | None, typer.Option(envvar="WOW_MQTT_URL", help="External broker")] = None,
    redis_url: Annotated[str | None, typer.Option(envvar="WOW_REDIS_URL", help="External Redis")] = None,
    port: Annotated[int, typer.Option(help="Gateway (Studio) port")] = 8700,
    web_dir: Annotated[Path | None, typer.Option(help="Built Studio to serve")] = None,
    vessels: Annotated[int, typer.Option(min=0, max=200, help="Simulated vessels (SITL agents) to run")] = 0,
    scenario: Annotated[str, typer.Option(help="SITL environment for --vessels")] = "calm",
    ready_timeout: Annotated[
        float, typer.Option(min=1.0, envvar="WOW_READY_TIMEOUT_S", help="Seconds to wait for every service")
    ] = 180.0,
) -> None:
    """Start the whole shore stack on this machine; a process that dies is restarted with backoff."""
    from wow_cli.up import default_web_dir, run_up

    opts = UpOptions(
        data_dir=data_dir,
        mqtt_url=mqtt_url,
        redis_url=redis_url,
        gateway_port=port,
        web_dir=web_dir or default_web_dir(),
        vessels=vessels,
        scenario=scenario,
    )
    raise typer.Exit(run_up(opts, ready_timeout_s=ready_timeout))


@deploy_app.command("render")
def deploy_render(
    out: Annotated[Path, typer.Option(help="deploy/ directory")] = Path("deploy"),
) -> None:
    """Re-render generated deployment files (the Mosquitto ACLs and config)."""
    from wow_cli.stack.acl import DEPLOY_FILES

    for name, text in DEPLOY_FILES.items():
        (out / "mosquitto" / name).write_text(text)
        typer.echo(f"wrote {out / 'mosquitto' / name}")


def sim(ctx: typer.Context) -> None:
    """Fly N vessel agents in SITL and score them against ground truth (see `wow sim --help`).

    --vessels N --scenario NAME [--show SHOW] [--duration S] [--workers W] [--json] [--truth-out FILE]
    """
    from wow_vessel.cli import main as vessel_main

    raise typer.Exit(vessel_main(["sim", *ctx.args]))


@vessel_app.command("run", context_settings=_FORWARD)
def vessel_run(ctx: typer.Context) -> None:
    """Run one agent as on a boat (forwards to `wow-vessel run`)."""
    from wow_vessel.cli import main as vessel_main

    raise typer.Exit(vessel_main(["run", *ctx.args]))


def version() -> None:
    """Print versions."""
    from wow_proto import PROTO_VERSION

    typer.echo(f"wow 0.1.0, proto {PROTO_VERSION}, pid {os.getpid()}")


COMMANDS: dict[str, Callable[[typer.Typer], None]] = {
    "deploy": _here("deploy", deploy_app),
    "plan": _lazy("plan", "plan_cmd", "plan_app"),
    "analyze": _lazy("analyze", "analyze_cmd", "analyze"),
    "compile": _lazy("compile", "show_cmd", "compile_cmd"),
    "example": _lazy("example", "show_cmd", "example"),
    "show": _lazy("show", "show_cmd", "show_app"),
    "import": _lazy("import", "import_cmd", "import_app"),
    "rtk": _lazy("rtk", "rtk_cmd", "rtk_app"),
    "console": _lazy("console", "console_cmd", "console"),
    "stage": _lazy("stage", "demo_cmd", "stage"),
    "fault": _lazy("fault", "demo_cmd", "fault"),
    "report": _lazy("report", "demo_cmd", "report"),
    "env": _lazy("env", "env_cmd", "env"),
    "up": _here("up", up),
    "sim": _here("sim", sim, context_settings=_FORWARD),
    "vessel": _here("vessel", vessel_app),
    "version": _here("version", version),
}
"""Every command, in the order `wow --help` lists them, by what registers it."""


def __getattr__(name: str) -> typer.Typer:
    if name == "app":  # the whole command line, for tests that drive it in-process
        return build()
    raise AttributeError(name)


def main(argv: list[str] | None = None) -> None:
    args = sys.argv[1:] if argv is None else argv
    build(args[0] if args else None)(args)


if __name__ == "__main__":
    main()
