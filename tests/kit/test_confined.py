"""A codec run on a client's bytes: capped memory, CPU time and output, and killed at its timeout."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from wow_kit import confined


def test_a_confined_process_runs_under_the_caps() -> None:
    with subprocess.Popen(["sleep", "5"]) as proc:
        confined.confine(proc.pid, 7)
        limits = Path(f"/proc/{proc.pid}/limits").read_text()
        proc.kill()
    _assert_capped(limits, 7)


def test_the_caps_hold_from_the_codecs_first_instruction() -> None:
    """The codec reads its own limits as it starts: no window in which a file is parsed uncapped."""
    ran = confined.run_confined(["cat", "/proc/self/limits"], 9)
    assert ran.returncode == 0
    _assert_capped(ran.stdout.decode(), 9)


def test_without_a_prlimit_command_the_caps_are_set_after_the_spawn(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    monkeypatch.setattr(confined, "MEMORY_BYTES", 256 << 20)
    hog = "import time; time.sleep(0.5); b = bytearray(1 << 30)"
    assert confined.run_confined([sys.executable, "-c", hog], 30).returncode != 0


def _assert_capped(limits: str, cpu_s: int) -> None:
    caps = {
        "Max address space": confined.MEMORY_BYTES,
        "Max cpu time": cpu_s,
        "Max file size": confined.OUTPUT_BYTES,
    }
    for name, cap in caps.items():
        line = next(row for row in limits.splitlines() if row.startswith(name))
        assert line.split()[-3:-1] == [str(cap), str(cap)], line


def test_it_feeds_stdin_returns_what_it_said_and_kills_it_at_the_timeout(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    echo = "import sys; d = sys.stdin.buffer.read(); sys.stdout.buffer.write(d[::-1]); sys.stderr.write('ok')"
    ran = confined.run_confined([sys.executable, "-c", echo], 30, stdin=b"abc")
    assert (ran.returncode, ran.stdout, ran.stderr) == (0, b"cba", b"ok")
    with pytest.raises(subprocess.TimeoutExpired):
        confined.run_confined(["sleep", "30"], 1)
    # Past its memory cap, an allocation fails inside the process, not in the caller.
    monkeypatch.setattr(confined, "MEMORY_BYTES", 256 << 20)
    hog = "b = bytearray(1 << 30)"
    assert confined.run_confined([sys.executable, "-c", hog], 30).returncode != 0
