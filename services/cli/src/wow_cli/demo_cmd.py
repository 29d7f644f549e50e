"""Commands for a stack started by ``wow up``: put the example show on it, break a simulated vessel, report.

wow stage --vessels 8           # example audio → audio service, project → show store, compile → show hash
wow fault vessel-03 --clock-skew 0.5     # SITL only: the receiver clock runs 0.5 s ahead
wow fault vessel-05 --link-cut 60        # SITL only: the LTE link is dead for 60 s
wow report                      # per-vessel RMSE, max deviation, ground-truth min separation, flags
"""

from __future__ import annotations

import io
import time
from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import httpx
import numpy as np
import typer
from pydantic import ValidationError
from wow_proto.audio import AudioInfo, AudioStatus
from wow_proto.fleet import FleetView, RunReport
from wow_proto.planner import CompileOutcome, CompileRequest
from wow_proto.project import AudioRef, Project
from wow_proto.rest import JobStatus
from wow_proto.sim import SimFaults, TruthSample

from wow_cli.progress import stages_for
from wow_cli.show_cmd import figures_line
from wow_cli.stack.info import read_stack

DataDir = Annotated[Path, typer.Option(help="The `wow up` data directory")]


def _stack(data_dir: Path) -> tuple[dict[str, str], dict[str, str]]:
    found = read_stack(data_dir)
    if found is None:
        typer.echo(f"no running stack in {data_dir} (start one with `wow up`)", err=True)
        raise typer.Exit(2)
    info, creds = found
    return info.urls, {"Authorization": f"Bearer {creds.api_token}"}


def _ok(resp: httpx.Response, what: str) -> httpx.Response:
    if resp.status_code >= 400:
        typer.echo(f"{what} failed ({resp.status_code}): {resp.text[:500]}", err=True)
        raise typer.Exit(1)
    return resp


def stage(
    data_dir: DataDir = Path(".wow"),
    vessels: Annotated[int, typer.Option(min=1, max=200, help="Vessels the show is for")] = 8,
    name: Annotated[str, typer.Option(help="Project name")] = "Example show",
) -> None:
    """Create the example project on the running stack, compile it, and print the show's hash."""
    import soundfile as sf
    from wow_audio.synth import click_track
    from wow_planner.example import DURATION_S, example_project

    urls, auth = _stack(data_dir)
    buf = io.BytesIO()
    sf.write(buf, click_track(DURATION_S, sr=22050, stereo=False, second_half_pad=True), 22050, format="WAV")
    wav = buf.getvalue()
    names = ["uploading the audio", "analysing the audio", "storing the project", "compiling the show"]
    with httpx.Client(timeout=120, headers=auth) as http, stages_for(names, quiet=False) as progress:
        with progress.stage("uploading the audio"):
            info = AudioInfo.model_validate_json(
                _ok(
                    http.post(f"{urls['audio']}/v1/audio", files={"file": ("example.wav", wav)}),
                    "audio upload",
                ).content
            )
            _ok(http.put(f"{urls['showstore']}/v1/audio/{info.audio_id}", content=wav), "audio archive")
        with progress.stage("analysing the audio"):
            _wait_analysed(http, urls["audio"], info.audio_id)
        with progress.stage("storing the project"):
            project = _fleet_of(example_project(info.audio_id), vessels, name)
            project = project.model_copy(
                update={"audio": AudioRef(audio_id=info.audio_id, filename="example.wav")}
            )
            _ok(
                http.post(
                    f"{urls['showstore']}/v1/projects",
                    content=project.model_dump_json(),
                    headers={"Content-Type": "application/json"},
                ),
                "project create",
            )
        with progress.stage("compiling the show"):
            job = JobStatus.model_validate_json(
                _ok(
                    http.post(
                        f"{urls['planner']}/v1/compile",
                        content=CompileRequest(project_id=project.id).model_dump_json(),
                        headers={"Content-Type": "application/json"},
                    ),
                    "compile",
                ).content
            )
            outcome = _wait_compiled(http, urls["planner"], job.job_id)
    typer.echo(f"project {project.id}; show {outcome.content_hash}")
    r = outcome.report
    typer.echo(f"  {'valid' if r.ok else f'INVALID: {len(r.violations)} violations'}; {figures_line(r)}")
    for v in r.violations[:10]:
        typer.echo(f"  - {v.message} (clip {v.clip_id})")
    typer.echo(outcome.content_hash)
    if not r.ok:
        raise typer.Exit(2)  # staged, but not a show to fly: a script must not go on to upload it


def _fleet_of(project: Project, vessels: int, name: str) -> Project:
    fleet = project.fleet.model_copy(update={"vessel_count": vessels})
    return project.model_copy(update={"fleet": fleet, "name": name})


def _until(what: str, check: Callable[[], str | None], timeout_s: float) -> None:
    """Poll check() until it says "done"; any other string is a failure to report. Exits on either."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        verdict = check()
        if verdict == "done":
            return
        if verdict is not None:
            typer.echo(f"{what} failed: {verdict}", err=True)
            raise typer.Exit(1)
        time.sleep(0.3)
    typer.echo(f"{what} did not finish in time", err=True)
    raise typer.Exit(1)


def _wait_analysed(http: httpx.Client, audio_url: str, audio_id: str) -> None:
    def check() -> str | None:
        info = AudioInfo.model_validate_json(
            _ok(http.get(f"{audio_url}/v1/audio/{audio_id}"), "audio").content
        )
        if info.status is AudioStatus.FAILED:
            return info.error or "failed"
        return "done" if info.status is AudioStatus.READY else None

    _until("audio analysis", check, 180)


def _wait_compiled(http: httpx.Client, planner_url: str, job_id: str) -> CompileOutcome:
    def check() -> str | None:
        status = JobStatus.model_validate_json(
            _ok(http.get(f"{planner_url}/v1/jobs/{job_id}"), "job").content
        )
        if status.state.value == "failed":
            return status.message or "failed"
        return "done" if status.state.value == "done" else None

    _until("compile", check, 300)
    raw = _ok(http.get(f"{planner_url}/v1/jobs/{job_id}/result"), "result").content
    return CompileOutcome.model_validate_json(raw)


# ---- SITL fault injection --------------------------------------------------------------------------
def fault(
    vessel_id: Annotated[str, typer.Argument(help="A simulated vessel of the stack")],
    data_dir: DataDir = Path(".wow"),
    clock_skew: Annotated[float | None, typer.Option(help="Receiver GPS clock error [s]")] = None,
    link_cut: Annotated[
        float | None, typer.Option(help="Kill the vessel's LTE link for this long [s]")
    ] = None,
    clear: Annotated[bool, typer.Option(help="Heal everything")] = False,
) -> None:
    """Break a simulated vessel of the running stack (it reads the file within half a second)."""
    vessel_dir = data_dir.resolve() / "vessels" / vessel_id
    if not vessel_dir.is_dir():
        typer.echo(f"no simulated vessel {vessel_id} under {data_dir}", err=True)
        raise typer.Exit(2)
    path = vessel_dir / "sim-faults.json"
    current = SimFaults()
    if path.exists() and not clear:
        try:
            current = SimFaults.model_validate_json(path.read_bytes())
        except ValidationError:
            current = SimFaults()
    update: dict[str, float | None] = {}
    if clock_skew is not None:
        update["clock_skew_s"] = clock_skew
    if link_cut is not None:
        update["link_cut_until_unix_s"] = time.time() + link_cut
    faults = SimFaults.model_validate(current.model_dump() | update)
    tmp = path.with_suffix(".part")
    tmp.write_text(faults.model_dump_json())
    tmp.replace(path)
    typer.echo(faults.model_dump_json())


# ---- the run report --------------------------------------------------------------------------------
def truth_min_separation_m(data_dir: Path, since_gps_s: float) -> float | None:
    """Closest approach of any two simulated hulls since a GPS time, from their 10 Hz truth logs [m]."""
    from wow_vessel.sim.fleet import min_separation_m  # a second of imports (scipy) every command would pay

    tracks: dict[str, dict[int, tuple[float, float]]] = {}
    for log in sorted((data_dir / "vessels").glob("*/truth.jsonl")):
        rows: dict[int, tuple[float, float]] = {}
        for line in log.read_text().splitlines():
            try:
                s = TruthSample.model_validate_json(line)
            except ValidationError:
                continue  # a line cut short by a kill
            if s.gps_time_s >= since_gps_s:
                rows[round(s.gps_time_s * 10)] = (s.x_m, s.y_m)
        tracks[log.parent.name] = rows
    ticks = sorted(set().union(*(r.keys() for r in tracks.values()))) if tracks else []
    if len(tracks) < 2 or not ticks:
        return None
    pos = np.full((len(ticks), len(tracks), 2), np.nan)
    index = {t: i for i, t in enumerate(ticks)}
    for j, rows in enumerate(tracks.values()):
        for t, xy in rows.items():
            pos[index[t], j] = xy
    return min_separation_m(pos)


def report(
    data_dir: DataDir = Path(".wow"),
    as_json: Annotated[bool, typer.Option("--json", help="Print the report as JSON")] = False,
) -> None:
    """How the show went: per-vessel RMSE, max deviation, ground-truth min separation, every flag raised."""
    urls, auth = _stack(data_dir)
    with httpx.Client(timeout=30, headers=auth) as http:
        run = RunReport.model_validate_json(_ok(http.get(f"{urls['telemetry']}/v1/report"), "report").content)
        fleet = FleetView.model_validate_json(_ok(http.get(f"{urls['telemetry']}/v1/fleet"), "fleet").content)
    if fleet.active_show is not None:
        since = fleet.active_show.start_gps_time_s
        run = run.model_copy(update={"min_separation_m": truth_min_separation_m(data_dir.resolve(), since)})
    if as_json:
        typer.echo(run.model_dump_json(indent=2))
        return
    from rich.console import Console

    from wow_cli.console_view import report_view

    Console().print(report_view(run))
