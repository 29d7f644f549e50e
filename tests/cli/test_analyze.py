"""`wow analyze FILE --json` prints one JSON object on stdout and nothing else; bad files exit non-zero."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from wow_proto.audio import AnalyzeSummary

from tests.support.audio import write_click_track


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "wow_cli", "analyze", *args],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


def test_analyze_json(tmp_path: Path) -> None:
    path = write_click_track(tmp_path / "click.ogg", fmt="OGG", duration_s=10.0)
    proc = _run(str(path), "--json")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1
    summary = AnalyzeSummary.model_validate(json.loads(lines[0]))
    assert summary.tempo_bpm == pytest.approx(120.0, abs=0.5)
    assert summary.sample_rate_hz == 48_000
    assert len(summary.onset_strength) == len(summary.onsets_s)
    assert summary.downbeats_s[0] == pytest.approx(0.5, abs=0.03)


def test_analyze_refuses_bad_files(tmp_path: Path) -> None:
    bad = tmp_path / "notes.mp3"
    bad.write_text("definitely not audio")
    proc = _run(str(bad), "--json")
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert "not-audio" in proc.stderr


def test_analyze_reads_an_m4a_as_the_audio_service_does(tmp_path: Path) -> None:
    import imageio_ffmpeg

    source = write_click_track(tmp_path / "click.wav", fmt="WAV", duration_s=10.0)
    song = tmp_path / "song.m4a"
    ffmpeg = imageio_ffmpeg.get_ffmpeg_exe()
    subprocess.run([ffmpeg, "-loglevel", "error", "-i", str(source), "-c:a", "aac", str(song)], check=True)
    proc = _run(str(song), "--json")
    assert proc.returncode == 0, proc.stderr
    summary = AnalyzeSummary.model_validate(json.loads(proc.stdout))
    assert summary.tempo_bpm == pytest.approx(120.0, abs=0.5)
    assert summary.downbeats_s[0] == pytest.approx(0.5, abs=0.03)  # the encoder's priming is cut
    assert not any(tmp_path.glob("*.flac"))  # the decode went to a temporary copy
