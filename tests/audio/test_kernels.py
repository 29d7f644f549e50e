"""The numba cache lock: a second process waits while the first fills the cache, and runs once it is done."""

from __future__ import annotations

import contextlib
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from wow_audio import kernels
from wow_audio.kernels import cache_lock, first_use, lock_path

WAITER = """
import sys, time
from pathlib import Path
from wow_audio.kernels import cache_lock
print("trying", flush=True)
with cache_lock(Path(sys.argv[1])):
    print(f"got {time.time():.3f}", flush=True)
"""


def test_a_second_process_waits_for_the_lock_then_gets_it(tmp_path: Path) -> None:
    path = tmp_path / "numba.lock"
    with cache_lock(path):
        waiter = subprocess.Popen(
            [sys.executable, "-c", WAITER, str(path)], stdout=subprocess.PIPE, text=True
        )
        assert waiter.stdout is not None
        assert waiter.stdout.readline().strip() == "trying"
        time.sleep(1.0)
        assert waiter.poll() is None  # still waiting: the lock is held here
        released_at = time.time()
    out, _ = waiter.communicate(timeout=30)
    assert waiter.returncode == 0
    assert float(out.split()[-1]) >= released_at - 0.01


def test_the_lock_is_one_per_environment_and_cache_dir(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    default = lock_path()
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/data/.numba")
    assert lock_path() != default and lock_path() == lock_path()


def test_an_unusable_lock_path_runs_the_work_unlocked(tmp_path: Path) -> None:
    ran = []
    with cache_lock(tmp_path / "missing-dir" / "numba.lock"):
        ran.append(True)
    assert ran == [True]


@pytest.fixture
def locks_taken(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """A cold process (no analysis finished yet), counting the times the cache lock is taken."""
    taken: list[int] = []

    @contextlib.contextmanager
    def counting(path: Path | None = None) -> Iterator[None]:
        taken.append(1)
        yield

    monkeypatch.setattr(kernels, "_warm", threading.Event())
    monkeypatch.setattr(kernels, "cache_lock", counting)
    return taken


def test_only_the_first_analysis_of_a_process_takes_the_lock(locks_taken: list[int]) -> None:
    for _ in range(3):
        with first_use():
            pass
    assert locks_taken == [1]


def test_a_failed_first_analysis_leaves_the_next_to_take_the_lock(locks_taken: list[int]) -> None:
    with pytest.raises(RuntimeError), first_use():
        raise RuntimeError("decoder crashed")
    with first_use():
        pass
    with first_use():
        pass
    assert locks_taken == [1, 1]
