"""numba's kernels (librosa's and ours), compiled or loaded from numba's disk cache by one process at a time.

numba's cache (`cache=True`) is not safe for processes that fill it at once: three `wow analyze` runs
started together on a cold cache crashed with SIGSEGV in 3 runs of 15 on this project's CI machine
(numba 0.68; the crash is in librosa's cached kernels), and a test run on two workers lost an audio
service to it. So a process's first analysis, which compiles what the cache lacks or loads what it has,
runs under one inter-process lock per environment (`first_use`, around the pipeline's `analyze`); after
it, analyses run side by side.

`python -m wow_audio.kernels` fills the cache once (the bootstrap runs it after installing).
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import logging
import os
import sys
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np

log = logging.getLogger(__name__)
WARM_SR_HZ = 22_050
WARM_S = 8.0
"""Long enough for every stage of the pipeline to run (the beat tracker wants at least 4 s) [s]."""
_first = threading.Lock()
_warm = threading.Event()
"""Whether an analysis has finished in this process: every kernel it needs is compiled or loaded."""


def lock_path() -> Path:
    """The lock of the caches this process would fill: one per Python environment and NUMBA_CACHE_DIR."""
    key = f"{sys.prefix}\0{os.environ.get('NUMBA_CACHE_DIR', '')}"
    return Path(tempfile.gettempdir()) / f"wow-numba-{hashlib.sha256(key.encode()).hexdigest()[:16]}.lock"


@contextlib.contextmanager
def cache_lock(path: Path | None = None) -> Iterator[None]:
    """Held while numba may write its cache. Where the lock cannot be made (a read-only temp directory,
    another user's file), the work runs unlocked rather than not at all."""
    try:
        fd = os.open(path or lock_path(), os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as exc:
        log.warning("numba cache lock unavailable, compiling unlocked", extra={"error": str(exc)})
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # closing releases the lock


@contextlib.contextmanager
def first_use() -> Iterator[None]:
    """Around an analysis: the process's first runs under the cache lock, and other threads of the process
    wait for it; once one has finished, analyses run free. One that fails leaves the next to take the lock."""
    if not _warm.is_set():
        with _first:
            if not _warm.is_set():
                with cache_lock():
                    yield
                _warm.set()
                return
    yield


def warm_up() -> None:
    """Run the pipeline once on a few seconds of noise, so numba compiles (or loads) every kernel before the
    first real track."""
    from wow_audio.analysis.pipeline import analyze

    noise = np.random.default_rng(0).standard_normal(int(WARM_SR_HZ * WARM_S)) * 0.1
    analyze(noise.astype(np.float32), WARM_SR_HZ)


if __name__ == "__main__":
    warm_up()
