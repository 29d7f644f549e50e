"""The LMMS split's truth: the project's own tempo and bars, from the song's start, where there is sound."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from bench.rhythm_lmms import Head, grid, project_xml, read_head, sound_span, track_of

PROJECT = b"""<?xml version="1.0"?>
<!DOCTYPE lmms-project>
<lmms-project version="1.0" creator="LMMS" type="song">
  <head timesig_numerator="3" timesig_denominator="4" bpm="96" mastervol="100"/>
  <song><trackcontainer type="song"/></song>
</lmms-project>
"""

AUTOMATED = b"""<?xml version="1.0"?>
<lmms-project version="1.0" type="song">
  <head timesig_numerator="4" timesig_denominator="4" mastervol="100"><bpm value="128" id="4711"/></head>
  <song><trackcontainer type="song"><track type="5"><automationtrack/>
    <automationpattern pos="0" len="192"><time pos="0" value="128"/><object id="4711"/></automationpattern>
  </track></trackcontainer></song>
</lmms-project>
"""


def _qcompress(xml: bytes) -> bytes:
    return struct.pack(">I", len(xml)) + zlib.compress(xml)


def test_a_compressed_project_reads_as_its_plain_xml() -> None:
    assert project_xml(_qcompress(PROJECT)) == PROJECT
    assert project_xml(PROJECT) == PROJECT


def test_the_head_gives_tempo_and_signature_and_says_when_the_tempo_is_automated() -> None:
    assert read_head(PROJECT) == Head(bpm=96.0, numerator=3, denominator=4, tempo_automated=False)
    automated = read_head(AUTOMATED)
    assert automated.bpm == 128.0 and automated.tempo_automated
    with pytest.raises(ValueError, match="no <head>"):
        read_head(b"<lmms-project/>")


def test_the_grid_counts_quarters_and_bars_from_the_song_start() -> None:
    beats, downs, per_bar, stated = grid(Head(120.0, 3, 4, False), 6.0)
    np.testing.assert_allclose(beats, np.arange(0.0, 6.01, 0.5))
    np.testing.assert_allclose(downs, np.arange(0.0, 6.01, 1.5))
    assert per_bar == 3 and stated


def test_a_compound_meter_beats_in_dotted_quarters() -> None:
    beats, downs, per_bar, stated = grid(Head(120.0, 6, 8, False), 6.0)
    np.testing.assert_allclose(np.diff(beats), 0.75)  # three eighths at 240 eighths a minute
    np.testing.assert_allclose(np.diff(downs), 1.5)
    assert per_bar == 2 and stated


@pytest.mark.parametrize("signature", [(8, 4), (1, 1)])
def test_bars_of_eight_quarters_or_one_whole_note_count_as_four_four_unstated(
    signature: tuple[int, int],
) -> None:
    beats, downs, per_bar, stated = grid(Head(140.0, *signature, False), 10.0)
    np.testing.assert_allclose(np.diff(beats), 60.0 / 140.0)
    assert per_bar == 4 and not stated
    np.testing.assert_allclose(downs, beats[::4])


def test_sound_span_finds_the_first_and_last_sound() -> None:
    sr = 1000
    audio = np.zeros(10 * sr, dtype=np.float32)
    audio[2 * sr : 7 * sr] = np.sin(np.arange(5 * sr) * 0.3)
    first, last = sound_span(audio, sr) or (0.0, 0.0)
    assert first == pytest.approx(2.0, abs=0.03) and last == pytest.approx(7.0, abs=0.03)
    assert sound_span(np.zeros(sr, dtype=np.float32), sr) is None


def test_the_truth_starts_at_the_bar_the_first_sound_falls_in(tmp_path: Path) -> None:
    sr = 1000
    audio = np.zeros(40 * sr, dtype=np.float32)
    audio[int(5.2 * sr) : 38 * sr] = 0.5
    track = track_of("x", Head(120.0, 4, 4, False), audio, sr, tmp_path / "x.wav")
    assert track is not None
    assert track.beats_s[0] == 4.0 and track.downbeats_s[0] == 4.0  # the bar from 4 s holds 5.2 s
    assert track.beats_s[-1] <= 38.0 and track.main_beats_per_bar == 4
    assert track.tempo_bpm == pytest.approx(120.0) and track.meter_stated


def test_a_render_with_too_little_sound_is_left_out(tmp_path: Path) -> None:
    sr = 1000
    audio = np.zeros(40 * sr, dtype=np.float32)
    audio[: 15 * sr] = 0.5
    assert track_of("short", Head(120.0, 4, 4, False), audio, sr, tmp_path / "s.wav") is None


def _fake_lmms(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, crashes: int, status: int = 0) -> Path:
    """An `lmms` on PATH that dies of a segfault on its first `crashes` runs, then exits with `status`;
    each run is counted in a file."""
    runs = tmp_path / "runs"
    runs.write_text("")
    script = tmp_path / "bin" / "lmms"
    script.parent.mkdir()
    script.write_text(
        "#!/bin/sh\n"
        f"echo run >> {runs}\n"
        f'if [ "$(wc -l < {runs})" -le {crashes} ]; then kill -SEGV $$; fi\n'
        f"exit {status}\n"
    )
    script.chmod(0o755)
    monkeypatch.setenv("PATH", f"{script.parent}:/usr/bin:/bin")
    return runs


@pytest.mark.parametrize(
    ("crashes", "status", "fails", "runs"), [(2, 0, False, 3), (3, 0, True, 3), (0, 1, True, 1)]
)
def test_a_render_that_crashes_is_retried_but_a_refusal_is_not(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, crashes: int, status: int, fails: bool, runs: int
) -> None:
    import subprocess

    from bench.rhythm_lmms import render

    counted = _fake_lmms(tmp_path, monkeypatch, crashes, status)
    if fails:
        with pytest.raises(subprocess.CalledProcessError):
            render(tmp_path / "song.mmpz", tmp_path / "song.wav")
    else:
        render(tmp_path / "song.mmpz", tmp_path / "song.wav")
    assert len(counted.read_text().splitlines()) == runs
