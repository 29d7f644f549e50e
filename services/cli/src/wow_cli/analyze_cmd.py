"""``wow analyze FILE``: the audio pipeline on one file."""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Annotated

import numpy as np
import numpy.typing as npt
import typer

from wow_cli.progress import stages_for


def _round(values: object, digits: int = 4) -> list[float]:
    return [round(float(v), digits) for v in values]  # type: ignore[attr-defined]


def _decoded(file: Path) -> tuple[npt.NDArray[np.float32], int]:
    """The track as mono samples [1; full scale] and its rate [Hz]; an m4a through ffmpeg first, as the
    audio service takes it."""
    from wow_audio.analysis.decode import MAX_DURATION_S, probe
    from wow_audio.analysis.pipeline import mono_from_file
    from wow_audio.intake import flac_from_mp4, is_mp4

    if not is_mp4(file):
        probe(file)
        return mono_from_file(file)
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(shutil.copy(file, Path(tmp) / "track.m4a"))
        flac_from_mp4(copy, MAX_DURATION_S)
        probe(copy)
        return mono_from_file(copy)


def analyze(
    file: Annotated[Path, typer.Argument(help="wav, flac, aiff, ogg, mp3 or m4a", exists=False)],
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object and nothing else")] = False,
    backend: Annotated[
        str,
        typer.Option(
            help="Rhythm tracker: wow (default, MIT), librosa (ISC), none, madmom (extra; NC weights)"
        ),
    ] = "wow",
) -> None:
    """Analyse a track: tempo, beats, bars, onsets and sections."""
    from wow_audio.analysis.decode import AudioRejectedError
    from wow_audio.analysis.pipeline import analyze as run_pipeline
    from wow_proto.audio import AnalyzeSummary

    if not file.is_file():
        typer.echo(f"error: {file} is not a file", err=True)
        raise typer.Exit(2)
    from wow_audio.documents import rhythm_sections
    from wow_audio.rhythm.backends import BackendUnavailableError, UnknownBackendError, get_backend

    try:
        chosen = get_backend(backend)
    except UnknownBackendError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    if not as_json:
        typer.echo(f"rhythm backend: {chosen.name} — licence: {chosen.licence}", err=True)
    started = time.perf_counter()
    try:
        with stages_for(["decoding", "analysing"], quiet=as_json) as progress:
            with progress.stage("decoding"):
                mono, sr = _decoded(file)
            with progress.stage("analysing"):
                feats = run_pipeline(mono, sr, backend=chosen.name)
    except AudioRejectedError as exc:
        typer.echo(f"error: {exc} ({exc.reason})", err=True)
        raise typer.Exit(2) from exc
    except BackendUnavailableError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    summary = AnalyzeSummary(
        duration_s=round(feats.duration_s, 4),
        sample_rate_hz=sr,
        tempo_bpm=round(feats.tempo_bpm, 3),
        beats_s=_round(feats.beats_s),
        downbeats_s=_round(feats.downbeats_s),
        onsets_s=_round(feats.onsets_s),
        onset_strength=_round(feats.onset_strength),
        sections_s=_round(feats.sections_s),
        elapsed_s=round(time.perf_counter() - started, 4),
        beats_per_bar=int(np.bincount(feats.beats_per_bar).argmax()) if len(feats.beats_per_bar) else 0,
        steady=feats.rhythm_steady,
        rhythm_sections=rhythm_sections(feats),
        backend=chosen.name,
        licence=chosen.licence,
    )
    if as_json:
        sys.stdout.write(summary.model_dump_json() + "\n")
        return
    bars = len(summary.downbeats_s)
    typer.echo(f"{file.name}: {summary.duration_s:.1f} s at {sr} Hz")
    if not summary.steady:
        typer.echo("  no steady pulse: no beat grid (set one by hand in the Studio, or import a tempo map)")
    else:
        typer.echo(
            f"  tempo {summary.tempo_bpm:.1f} BPM, {summary.beats_per_bar} beats a bar, "
            f"{len(summary.beats_s)} beats in {bars} bars"
        )
        for sec in summary.rhythm_sections:
            typer.echo(
                f"    {sec.start_s:7.1f}–{sec.end_s:7.1f} s  {sec.tempo_bpm:6.1f} BPM  "
                f"{sec.beats_per_bar}/bar, beats in {sec.subdivision}  confidence {sec.confidence:.2f}"
            )
    typer.echo(
        f"  {len(summary.onsets_s)} onsets, {len(summary.sections_s)} sections at "
        + ", ".join(f"{s:.1f}" for s in summary.sections_s)
        + " s"
    )
    typer.echo(f"  analysed in {summary.elapsed_s:.2f} s")
