"""``wow import``: formations planned in other tools (a Skybrush .skyc, one CSV per vehicle) as projects."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

if TYPE_CHECKING:
    from wow_planner.interop.paths_import import PathsImport

import_app = typer.Typer(no_args_is_help=True, help="Projects from other tools' files: .skyc, CSV.")
MaxVessels = Annotated[
    int | None, typer.Option("--fleet", help="Vessels in the fleet: a file with more vehicles is refused")
]
Out = Annotated[
    Path | None, typer.Option("--out", "-o", help="Project file to write (default: beside the input)")
]
AsJson = Annotated[bool, typer.Option("--json", help="Print what was written as JSON")]


def _refuse(message: str) -> typer.Exit:
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(1)


@import_app.command("skyc")
def skyc(
    file: Annotated[Path, typer.Argument(help="A Skybrush .skyc show")],
    out: Out = None,
    fleet: MaxVessels = None,
    as_json: AsJson = False,
) -> None:
    """A .skyc show as a project: one path per drone on the water, its yaw as heading, its music beside."""
    from wow_planner.interop.paths_import import PathsImportError, import_skyc

    try:
        done = import_skyc(file.read_bytes(), file.name, max_vessels=fleet)
    except OSError as exc:
        raise _refuse(f"cannot read {file}: {exc}") from exc
    except PathsImportError as exc:
        raise _refuse(str(exc)) from exc
    _write(done, out or file.with_suffix(".project.json"), as_json)


@import_app.command("csv")
def csv_dir(
    directory: Annotated[Path, typer.Argument(help="A directory of CSV files, one per vehicle: t,x,y[,z]")],
    out: Out = None,
    fleet: MaxVessels = None,
    as_json: AsJson = False,
) -> None:
    """One CSV per vehicle (rows t,x,y[,z] in seconds and metres, local ENU) as a project."""
    from wow_planner.interop.paths_import import PathsImportError, import_csv

    try:
        files = {p.name: p.read_text(encoding="utf-8") for p in sorted(directory.glob("*.csv"))}
        done = import_csv(files, max_vessels=fleet)
    except (OSError, UnicodeDecodeError) as exc:
        raise _refuse(f"cannot read {directory}: {exc}") from exc
    except PathsImportError as exc:
        raise _refuse(str(exc)) from exc
    _write(done, out or directory / "project.json", as_json)


def _write(done: PathsImport, out: Path, as_json: bool) -> None:
    from wow_proto.planner import ImportFileOutcome

    out.write_text(done.project.model_dump_json(indent=1))
    music = None
    if done.music is not None:
        music = out.with_name(Path(done.music[0]).name or "music.mp3")
        music.write_bytes(done.music[1])
    summary = ImportFileOutcome(
        project=str(out.resolve()),
        vessels=done.project.fleet.vessel_count,
        duration_s=done.project.duration_s,
        music=str(music.resolve()) if music else None,
        notes=done.notes,
    )
    if as_json:
        sys.stdout.write(summary.model_dump_json() + "\n")
        return
    typer.echo(f"project: {out} ({summary.vessels} vessels, {summary.duration_s} s)")
    for note in done.notes:
        typer.echo(f"  {note}")
    if music:
        typer.echo(f"music: {music} (compile with --audio {music.name} to fly it with the music)")
    typer.echo(f"next: wow compile {out}")
