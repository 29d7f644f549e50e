"""Start child processes, wait until each is ready, stop them all cleanly.

Each child leads its own process group and is told by the kernel to die with its parent (PR_SET_PDEATHSIG),
so neither Ctrl-C nor a crash of ``wow up`` leaves orphans behind.
"""

from __future__ import annotations

import contextlib
import ctypes
import logging
import os
import signal
import socket
import subprocess
import time
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)
_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


ReadyCheck = Callable[[], bool]


def tcp_ready(host: str, port: int) -> ReadyCheck:
    def check() -> bool:
        try:
            with socket.create_connection((host, port), timeout=0.3):
                return True
        except OSError:
            return False

    return check


def http_ready(url: str) -> ReadyCheck:
    def check() -> bool:
        try:
            with urllib.request.urlopen(url, timeout=1.0) as resp:  # noqa: S310 - URL built by us
                return bool(resp.status == 200)
        except OSError:
            return False

    return check


@dataclass
class ProcessSpec:
    name: str
    argv: list[str]
    ready: ReadyCheck
    env: dict[str, str] = field(default_factory=dict)
    log_path: Path | None = None


class StartError(RuntimeError):
    """A child exited or did not become ready in time."""


@dataclass
class Supervisor:
    procs: dict[str, subprocess.Popen[bytes]] = field(default_factory=dict)

    def start(self, spec: ProcessSpec) -> None:
        env = {**os.environ, **spec.env}
        if spec.log_path is None:
            self.procs[spec.name] = self._spawn(spec.argv, env, subprocess.DEVNULL)
            return
        spec.log_path.parent.mkdir(parents=True, exist_ok=True)
        with open(spec.log_path, "ab") as out:
            self.procs[spec.name] = self._spawn(spec.argv, env, out)

    @staticmethod
    def _spawn(argv: list[str], env: dict[str, str], out: Any) -> subprocess.Popen[bytes]:
        return subprocess.Popen(
            argv,
            env=env,
            stdout=out,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
            preexec_fn=_die_with_parent,  # noqa: PLW1509 - prctl only; the supervisor starts no threads
        )

    def wait_ready(self, specs: list[ProcessSpec], timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        pending = list(specs)
        while pending:
            for spec in list(pending):
                code = self.procs[spec.name].poll()
                if code is not None:
                    raise StartError(f"{spec.name} exited with code {code}; see {spec.log_path}")
                if spec.ready():
                    pending.remove(spec)
            if pending and time.monotonic() > deadline:
                names = ", ".join(s.name for s in pending)
                raise StartError(f"not ready after {timeout_s:.0f} s: {names}")
            if pending:
                time.sleep(0.1)

    def failed(self) -> list[tuple[str, int]]:
        return [(n, p.returncode) for n, p in self.procs.items() if p.poll() is not None]

    def stop_all(self, timeout_s: float = 10.0) -> None:
        """SIGTERM every process group in reverse start order, then SIGKILL what is left."""
        for proc in reversed(list(self.procs.values())):
            _signal_group(proc, signal.SIGTERM)
        deadline = time.monotonic() + timeout_s
        for proc in self.procs.values():
            remaining = max(0.1, deadline - time.monotonic())
            try:
                proc.wait(remaining)
            except subprocess.TimeoutExpired:
                _signal_group(proc, signal.SIGKILL)
                proc.wait(2.0)
        for proc in self.procs.values():
            _signal_group(proc, signal.SIGKILL)  # stragglers in the group, e.g. a service's worker
        self.procs.clear()


def _signal_group(proc: subprocess.Popen[bytes], sig: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, sig)
