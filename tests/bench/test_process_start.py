"""The process-start bench compares what it says: its reference finds no compiled library, ours does."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from bench.process_start import _import

PROBE = (
    "import importlib.util, os, pydantic; "
    "print(os.path.exists(importlib.util.cache_from_source(pydantic.__file__)))"
)


def _cached(env: dict[str, str]) -> bool:
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env, check=True)
    return done.stdout.strip() == "True"


def test_the_reference_finds_no_compiled_library_and_ours_does(tmp_path: Path) -> None:
    base = {k: v for k, v in os.environ.items() if k != "PYTHONPYCACHEPREFIX"}
    assert _cached(base)  # the bootstrap compiled the environment
    assert not _cached({**base, "PYTHONPYCACHEPREFIX": str(tmp_path)})


def test_an_import_that_fails_stops_the_bench() -> None:
    with pytest.raises(RuntimeError, match="no_such_module"):
        _import("no_such_module", env=dict(os.environ))
