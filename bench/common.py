"""Benchmark helpers: repeated timing, machine description, one line of results per figure."""

from __future__ import annotations

import contextlib
import os
import platform
import socket
import statistics
import subprocess
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any


def machine() -> str:
    cpu = "unknown cpu"
    try:
        for line in open("/proc/cpuinfo"):  # noqa: SIM115 - tiny read
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def timeit(fn: Callable[[], Any], *, repeat: int = 5, warmup: int = 1) -> dict[str, float]:
    """Median and best wall time of fn [s]."""
    for _ in range(warmup):
        fn()
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return {"median_s": statistics.median(samples), "best_s": min(samples)}


@dataclass(frozen=True)
class Timing:
    """Wall times of one side of a comparison [s]."""

    samples: tuple[float, ...]

    @property
    def median_s(self) -> float:
        return statistics.median(self.samples)

    @property
    def min_s(self) -> float:
        return min(self.samples)

    @property
    def max_s(self) -> float:
        return max(self.samples)

    def text(self) -> str:
        return f"{self.median_s:.4g} s ({self.min_s:.4g}–{self.max_s:.4g})"

    def per(self, count: int) -> Timing:
        """The same rounds, each divided by the work units it timed (ticks, steps) [s per unit]."""
        return Timing(tuple(x / count for x in self.samples))


REPEAT = 5
"""Timed rounds per side, after the same warm-up: the least any published figure rests on."""


def interleaved(
    sides: dict[str, Callable[[], Any]], *, repeat: int = REPEAT, warmup: int = 1
) -> dict[str, Timing]:
    """Time every side the same way: the same warm-up, then `repeat` rounds, each round running every
    side once in turn, so drift on a shared machine (another job, a thermal step) hits all of them."""
    if repeat < REPEAT:
        raise ValueError(f"at least {REPEAT} repeats: a ratio must not rest on one slow run")
    for _ in range(warmup):
        for fn in sides.values():
            fn()
    samples: dict[str, list[float]] = {name: [] for name in sides}
    for _ in range(repeat):
        for name, fn in sides.items():
            t0 = time.perf_counter()
            fn()
            samples[name].append(time.perf_counter() - t0)
    return {name: Timing(tuple(v)) for name, v in samples.items()}


def report_pair(
    name: str, ours: Timing, reference: Timing, command: str, **extra: object
) -> dict[str, object]:
    """One comparison: both sides' median with min–max, the ratio at the medians, and what printed it."""
    row: dict[str, object] = {
        "bench": name,
        "ours": ours.text(),
        "reference": reference.text(),
        "ratio": round(reference.median_s / ours.median_s, 2) if ours.median_s > 0 else None,
        "rounds": len(ours.samples),
        **extra,
        "command": command,
        "date": time.strftime("%Y-%m-%d"),
        "machine": machine(),
    }
    print(row, flush=True)
    return row


def _command() -> str:
    """`uv run python -m bench NAME` for the bench module that called report."""
    import inspect

    for frame in inspect.stack()[2:]:
        module = frame.frame.f_globals.get("__name__", "")
        if module.startswith("bench.") and module != "bench.common":
            return f"uv run python -m bench {module.removeprefix('bench.')}"
    return "uv run python -m bench"


def report(name: str, ours_s: float, reference_s: float | None = None, **extra: object) -> dict[str, object]:
    """One figure without a paired reference (or with one timed elsewhere), with what printed it."""
    row: dict[str, object] = {"bench": name, "ours_s": round(ours_s, 6)}
    if reference_s is not None:
        row["reference_s"] = round(reference_s, 6)
        row["speedup"] = round(reference_s / ours_s, 2) if ours_s > 0 else None
    row.update(extra)
    row.setdefault("command", _command())
    row["date"], row["machine"] = time.strftime("%Y-%m-%d"), machine()
    print(row, flush=True)
    return row


@contextlib.contextmanager
def private_broker() -> Iterator[str]:
    """A Mosquitto of the benchmark's own, tuned as the deployed one is (deploy/mosquitto), open to anyone
    on loopback: the machine's shared broker is not configured like ours and other clients may be on it."""
    with tempfile.TemporaryDirectory() as tmp, socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
        probe.close()
        conf = Path(tmp) / "mosquitto.conf"
        lines = [f"listener {port} 127.0.0.1", "allow_anonymous true", "max_queued_messages 10000"]
        conf.write_text("\n".join([*lines, "set_tcp_nodelay true", ""]))
        proc = subprocess.Popen(
            ["mosquitto", "-c", str(conf)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        try:
            deadline = time.monotonic() + 10
            while time.monotonic() < deadline:
                with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=0.2):
                    break
                time.sleep(0.05)
            yield f"mqtt://127.0.0.1:{port}"
        finally:
            proc.terminate()
            proc.wait(10)
