"""Benchmark helpers: repeated timing, machine description, one line of results per figure."""

from __future__ import annotations

import os
import platform
import statistics
import time
from collections.abc import Callable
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


def report(name: str, ours_s: float, reference_s: float | None = None, **extra: object) -> dict[str, object]:
    row: dict[str, object] = {"bench": name, "ours_s": round(ours_s, 6)}
    if reference_s is not None:
        row["reference_s"] = round(reference_s, 6)
        row["speedup"] = round(reference_s / ours_s, 2) if ours_s > 0 else None
    row.update(extra)
    print(row, flush=True)
    return row
