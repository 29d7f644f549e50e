"""Waiting for a service started as its own process: ready on /readyz, or a failure that shows its log."""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

import httpx

READY_TIMEOUT_S = 120.0
"""A service's start [s]: a few seconds on a quiet machine, past 30 s on a loaded CI one (a console test
found the operator not yet listening after its 30 s wait and failed on a refused connection)."""


def wait_until_ready(
    url: str,
    proc: subprocess.Popen[bytes],
    log: Path | None = None,
    timeout_s: float = READY_TIMEOUT_S,
    path: str = "/readyz",
) -> None:
    """Return once `url` + `path` answers 200; raise AssertionError with the service's log (if it has one)
    if it exits first or the deadline passes, so a test or a bench never goes on against a service that is
    not there."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise AssertionError(f"the service exited ({proc.returncode}) before it was ready:\n{_tail(log)}")
        try:
            if httpx.get(f"{url}{path}", timeout=1).status_code == 200:
                return
        except httpx.HTTPError:
            pass
        time.sleep(0.1)
    raise AssertionError(f"{url} was not ready after {timeout_s:.0f} s:\n{_tail(log)}")


def _tail(log: Path | None, n_chars: int = 4000) -> str:
    return log.read_text(errors="replace")[-n_chars:] if log is not None and log.exists() else "(no log)"
