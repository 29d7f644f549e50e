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


def report(name: str, ours_s: float, reference_s: float | None = None, **extra: object) -> dict[str, object]:
    row: dict[str, object] = {"bench": name, "ours_s": round(ours_s, 6)}
    if reference_s is not None:
        row["reference_s"] = round(reference_s, 6)
        row["speedup"] = round(reference_s / ours_s, 2) if ours_s > 0 else None
    row.update(extra)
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
