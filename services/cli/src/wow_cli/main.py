"""The ``wow`` command line."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import typer

from wow_cli.analyze_cmd import analyze
from wow_cli.console_cmd import console
from wow_cli.demo_cmd import fault, report, stage
from wow_cli.env_cmd import env
from wow_cli.import_cmd import import_app
from wow_cli.plan_cmd import plan_app
from wow_cli.rtk_cmd import rtk_app
from wow_cli.show_cmd import compile_cmd, example, show_app
from wow_cli.stack.plan import UpOptions

app = typer.Typer(no_args_is_help=True, add_completion=False, help="Way of Water: fleet choreography tools.")
deploy_app = typer.Typer(no_args_is_help=True, help="Deployment artefacts.")
app.add_typer(deploy_app, name="deploy")
app.add_typer(plan_app, name="plan")
app.command("analyze")(analyze)
app.command("compile")(compile_cmd)
app.command("example")(example)
app.add_typer(show_app, name="show")
app.add_typer(import_app, name="import")
app.add_typer(rtk_app, name="rtk")
app.command("console")(console)
app.command("stage")(stage)
app.command("fault")(fault)
app.command("report")(report)
app.command("env")(env)


@app.command()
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


_FORWARD = {"allow_extra_args": True, "ignore_unknown_options": True, "help_option_names": []}


@app.command(context_settings=_FORWARD)
def sim(ctx: typer.Context) -> None:
    """Fly N vessel agents in SITL and score them against ground truth (see `wow sim --help`).

    --vessels N --scenario NAME [--show SHOW] [--duration S] [--workers W] [--json] [--truth-out FILE]
    """
    from wow_vessel.cli import main as vessel_main

    raise typer.Exit(vessel_main(["sim", *ctx.args]))


vessel_app = typer.Typer(no_args_is_help=True, help="The vessel agent.")
app.add_typer(vessel_app, name="vessel")


@vessel_app.command("run", context_settings=_FORWARD)
def vessel_run(ctx: typer.Context) -> None:
    """Run one agent as on a boat (forwards to `wow-vessel run`)."""
    from wow_vessel.cli import main as vessel_main

    raise typer.Exit(vessel_main(["run", *ctx.args]))


@app.command()
def version() -> None:
    """Print versions."""
    from wow_proto import PROTO_VERSION

    typer.echo(f"wow 0.1.0, proto {PROTO_VERSION}, pid {os.getpid()}")


def main() -> None:
    app()


if __name__ == "__main__":
    main()
