"""`wow up` as a child process, the way an operator runs it: its own process group, ready when it prints
``WOW_READY <studio url>``, stopped with Ctrl-C (SIGINT) and killed only if that does not end it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from wow_cli.stack.ports import free_port


@contextmanager
def wow_up(data: Path, *args: str, log: Path | None = None) -> Iterator[str]:
    """Run `wow up ARGS --data-dir DATA` on a free port; yield the Studio URL. Its stderr goes to `log`."""
    cmd = [sys.executable, "-m", "wow_cli", "up", *args, "--data-dir", str(data), "--port", str(free_port())]
    err = log.open("wb") if log else subprocess.DEVNULL
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=err, start_new_session=True)
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline().decode()
        if not line.startswith("WOW_READY"):
            tail = log.read_text(errors="replace")[-3000:] if log else ""
            raise RuntimeError(f"wow up did not come up: {line!r}\n{tail}")
        yield line.split()[1]
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(60)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
        if proc.stdout is not None:
            proc.stdout.close()
        if log and not isinstance(err, int):
            err.close()
