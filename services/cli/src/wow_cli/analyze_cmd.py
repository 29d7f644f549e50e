"""``wow analyze FILE``: the audio pipeline on one file."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Annotated

import typer


def _round(values: object, digits: int = 4) -> list[float]:
    return [round(float(v), digits) for v in values]  # type: ignore[attr-defined]


def analyze(
    file: Annotated[Path, typer.Argument(help="wav, flac, ogg or mp3", exists=False)],
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object and nothing else")] = False,
) -> None:
    """Analyse a track: tempo, beats, bars, onsets and sections."""
    from wow_audio.analysis.decode import AudioRejectedError, probe
    from wow_audio.analysis.pipeline import analyze as run_pipeline
    from wow_audio.analysis.pipeline import mono_from_file
    from wow_proto.audio import AnalyzeSummary

    if not file.is_file():
        typer.echo(f"error: {file} is not a file", err=True)
        raise typer.Exit(2)
    started = time.perf_counter()
    try:
        probe(file)
        mono, sr = mono_from_file(file)
        feats = run_pipeline(mono, sr)
    except AudioRejectedError as exc:
        typer.echo(f"error: {exc} ({exc.reason})", err=True)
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
    )
    if as_json:
        sys.stdout.write(summary.model_dump_json() + "\n")
        return
    bars = len(summary.downbeats_s)
    typer.echo(f"{file.name}: {summary.duration_s:.1f} s at {sr} Hz")
    typer.echo(f"  tempo {summary.tempo_bpm:.1f} BPM, {len(summary.beats_s)} beats in {bars} bars")
    typer.echo(
        f"  {len(summary.onsets_s)} onsets, {len(summary.sections_s)} sections at "
        + ", ".join(f"{s:.1f}" for s in summary.sections_s)
        + " s"
    )
    typer.echo(f"  analysed in {summary.elapsed_s:.2f} s")
