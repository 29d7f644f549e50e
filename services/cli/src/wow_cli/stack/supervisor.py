"""Start child processes, wait until each is ready, restart the ones that die, stop them all cleanly.

Each child leads its own process group and is told by the kernel to die with its parent (PR_SET_PDEATHSIG),
so neither Ctrl-C nor a crash of ``wow up`` leaves orphans behind. A child that exits is started again
after a backoff that doubles with each quick death (1 s … 30 s) and resets once it has stayed up a minute:
one dead process never stops the rest of the stack.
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
import urllib.error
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


ReadyCheck = Callable[[], str | None]
"""None when the process is ready, else why not (shown while `wow up` waits)."""


def tcp_ready(host: str, port: int) -> ReadyCheck:
    def check() -> str | None:
        try:
            with socket.create_connection((host, port), timeout=0.3):
                return None
        except OSError as exc:
            return f"{host}:{port} does not accept connections ({exc.strerror or exc})"

    return check


def http_ready(url: str) -> ReadyCheck:
    def check() -> str | None:
        try:
            with urllib.request.urlopen(url, timeout=1.0) as resp:  # noqa: S310 - URL built by us
                return None if resp.status == 200 else f"{url} answered {resp.status}"
        except urllib.error.HTTPError as exc:
            return f"{url} answered {exc.code}: {_problem_detail(exc)}"
        except OSError as exc:
            return f"{url} does not answer ({getattr(exc, 'reason', exc)})"

    return check


def always_ready() -> str | None:
    return None


def _problem_detail(exc: urllib.error.HTTPError) -> str:
    try:
        return str(exc.read(500).decode(errors="replace"))
    except OSError:
        return ""


BACKOFF_MIN_S = 1.0
BACKOFF_MAX_S = 30.0
STABLE_AFTER_S = 60.0
"""A child up this long is healthy again: its next death restarts it after the shortest backoff [s]."""


@dataclass
class ProcessSpec:
    name: str
    argv: list[str]
    ready: ReadyCheck
    env: dict[str, str] = field(default_factory=dict)
    log_path: Path | None = None
    run_as: str | None = None
    """An unprivileged account to start the child as (when we are root): it is that user from its first
    instruction, and still dies with us (a process that drops privileges itself loses PR_SET_PDEATHSIG)."""
    pass_fds: tuple[int, ...] = ()
    """Descriptors the child inherits: a service's listening socket, held here across its restarts."""


class StartError(RuntimeError):
    """A child exited or did not become ready in time."""


@dataclass
class _Child:
    spec: ProcessSpec
    proc: subprocess.Popen[bytes]
    started_s: float
    restarts: int = 0
    backoff_s: float = BACKOFF_MIN_S
    restart_at_s: float | None = None


@dataclass
class Supervisor:
    clock: Callable[[], float] = time.monotonic
    children: dict[str, _Child] = field(default_factory=dict)

    @property
    def procs(self) -> dict[str, subprocess.Popen[bytes]]:
        return {name: c.proc for name, c in self.children.items()}

    def start(self, spec: ProcessSpec) -> None:
        old = self.children.get(spec.name)
        child = _Child(spec, self._launch(spec), self.clock())
        if old is not None:
            child.restarts, child.backoff_s = old.restarts, old.backoff_s
        self.children[spec.name] = child

    def _launch(self, spec: ProcessSpec) -> subprocess.Popen[bytes]:
        env = {**os.environ, **spec.env}
        if spec.log_path is None:
            return self._spawn(spec, env, subprocess.DEVNULL)
        spec.log_path.parent.mkdir(parents=True, exist_ok=True)
        # Logs may hold what a process printed about its peers: readable by the stack's owner only.
        fd = os.open(spec.log_path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
        os.fchmod(fd, 0o600)
        with os.fdopen(fd, "ab") as out:
            return self._spawn(spec, env, out)

    @staticmethod
    def _spawn(spec: ProcessSpec, env: dict[str, str], out: Any) -> subprocess.Popen[bytes]:
        # The child switches user before preexec_fn runs, so the death signal it sets there survives.
        run_as = spec.run_as
        return subprocess.Popen(
            spec.argv,
            env=env,
            stdout=out,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
            preexec_fn=_die_with_parent,  # noqa: PLW1509 - prctl only; the supervisor starts no threads
            user=run_as,
            group=_group_of(run_as),
            extra_groups=[] if run_as else None,
            pass_fds=spec.pass_fds,
        )

    def wait_ready(
        self, specs: list[ProcessSpec], timeout_s: float, on_wait: Callable[[str], None] | None = None
    ) -> None:
        """Until every spec is ready. on_wait hears, every few seconds, whom we wait for and why."""
        deadline = self.clock() + timeout_s
        pending = list(specs)
        reasons: dict[str, str] = {}
        next_report = self.clock() + 5.0
        while pending:
            for spec in list(pending):
                code = self.children[spec.name].proc.poll()
                if code is not None:
                    raise StartError(f"{spec.name} exited with code {code}; see {spec.log_path}")
                why = spec.ready()
                if why is None:
                    pending.remove(spec)
                    reasons.pop(spec.name, None)
                else:
                    reasons[spec.name] = why
            if pending and self.clock() > deadline:
                raise StartError(f"not ready after {timeout_s:.0f} s: {_waiting(pending, reasons)}")
            if pending and on_wait is not None and self.clock() >= next_report:
                on_wait(f"waiting for {_waiting(pending, reasons)}")
                next_report = self.clock() + 5.0
            if pending:
                time.sleep(0.1)

    def failed(self) -> list[tuple[str, int]]:
        return [(n, c.proc.returncode) for n, c in self.children.items() if c.proc.poll() is not None]

    def tend(self) -> list[str]:
        """Restart children that died, each after its backoff. Returns what happened, for the console."""
        now = self.clock()
        events = []
        for name, child in list(self.children.items()):
            code = child.proc.poll()
            if code is None:
                if now - child.started_s >= STABLE_AFTER_S:
                    child.backoff_s = BACKOFF_MIN_S
                continue
            if child.restart_at_s is None:
                child.restart_at_s = now + child.backoff_s
                events.append(f"{name} exited with code {code}; restarting in {child.backoff_s:.0f} s")
                continue
            if now >= child.restart_at_s:
                _signal_group(child.proc, signal.SIGKILL)  # what the dead leader left in its group
                self.start(child.spec)
                fresh = self.children[name]
                fresh.restarts = child.restarts + 1
                fresh.backoff_s = min(BACKOFF_MAX_S, child.backoff_s * 2)
                events.append(f"{name} restarted (restart {fresh.restarts}, pid {fresh.proc.pid})")
        return events

    def stop_all(self, timeout_s: float = 10.0) -> None:
        """SIGTERM every process group in reverse start order, then SIGKILL what is left."""
        procs = self.procs
        for proc in reversed(list(procs.values())):
            _signal_group(proc, signal.SIGTERM)
        deadline = time.monotonic() + timeout_s
        for proc in procs.values():
            remaining = max(0.1, deadline - time.monotonic())
            try:
                proc.wait(remaining)
            except subprocess.TimeoutExpired:
                _signal_group(proc, signal.SIGKILL)
                proc.wait(2.0)
        for proc in procs.values():
            _signal_group(proc, signal.SIGKILL)  # stragglers in the group, e.g. a service's worker
        self.children.clear()


def _group_of(user: str | None) -> int | None:
    import pwd

    return pwd.getpwnam(user).pw_gid if user else None


def _waiting(pending: list[ProcessSpec], reasons: dict[str, str]) -> str:
    return "; ".join(f"{s.name} ({reasons.get(s.name, 'not checked yet')})" for s in pending)


def _signal_group(proc: subprocess.Popen[bytes], sig: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, sig)
