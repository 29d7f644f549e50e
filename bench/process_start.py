"""How long a shore service or a SITL boat takes to import before it can start, with the environment's
bytecode and without it.

- Reference: the environment as `uv sync` leaves it, with no `.pyc` files, where Python may not write any
  (`PYTHONDONTWRITEBYTECODE`, set on our CI machines): every process compiles every module from source.
  Played here by pointing `PYTHONPYCACHEPREFIX` at a directory that holds the standard library's compiled
  files and nothing else: Python's own library is compiled as its installer left it, the rest is not.
- Ours: the same environment after the bootstrap has compiled it (`deploy/scripts/bootstrap.sh`).

Both sides run the same interpreter importing the same entry module, with `PYTHONDONTWRITEBYTECODE` set,
interleaved round by round after the same warm-up.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
import sysconfig
import tempfile
from collections.abc import Callable

from bench.common import REPEAT, interleaved, report_pair

ENTRIES = (
    "wow_audio.app",
    "wow_planner.app",
    "wow_showstore.app",
    "wow_telemetry.app",
    "wow_operator.app",
    "wow_vessel.cli",
)
COMMAND = "uv run python -m bench process_start"


def _import(module: str, *, env: dict[str, str]) -> None:
    done = subprocess.run(
        [sys.executable, "-c", f"import {module}"], capture_output=True, env=env, check=False
    )
    if done.returncode != 0:
        raise RuntimeError(f"import {module} failed: {done.stderr.decode()[-500:]}")


def _stdlib_only(prefix: str, env: dict[str, str]) -> None:
    """Compile the standard library, and only it, into the cache tree at prefix."""
    stdlib = sysconfig.get_paths()["stdlib"]
    skip = r"[/\\](test|tests|idlelib|lib2to3|site-packages)[/\\]"
    subprocess.run(
        [sys.executable, "-m", "compileall", "-q", "-j", "0", "-x", skip, stdlib],
        env={**env, "PYTHONPYCACHEPREFIX": prefix},
        capture_output=True,
        check=False,  # a few of the library's own files do not compile; they are never imported
    )


def run() -> None:
    with tempfile.TemporaryDirectory() as prefix:
        base = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
        base.pop("PYTHONPYCACHEPREFIX", None)
        _stdlib_only(prefix, base)
        uncompiled = {**base, "PYTHONPYCACHEPREFIX": prefix}
        for module in ENTRIES:
            sides: dict[str, Callable[[], None]] = {
                "reference": functools.partial(_import, module, env=uncompiled),
                "ours": functools.partial(_import, module, env=base),
            }
            times = interleaved(sides, repeat=REPEAT)
            report_pair(f"process start, import {module}", times["ours"], times["reference"], COMMAND)


if __name__ == "__main__":
    run()
