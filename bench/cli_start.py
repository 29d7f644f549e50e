"""How long one `wow` command takes to start: a fresh interpreter running the command's `--help`.

- Reference: the command line as Typer's docs build one, every command and sub-app registered at import
  (`build()`: every command module imported, as `wow_cli.main` did until 2026-12-24).
- Ours: `build(name)`, the command that runs and nothing else (what `wow` does now).

Both run the same interpreter, the same command and the same `--help` (nothing past the imports and the
help text), interleaved round by round after the same warm-up.
"""

from __future__ import annotations

import functools
import subprocess
import sys
from collections.abc import Callable

from bench.common import REPEAT, interleaved, report_pair

COMMANDS = ("version", "fault", "report", "console", "show")
PROBE = "from wow_cli.main import build; import sys; build({only!r})([{name!r}, *sys.argv[1:]])"


def _start(name: str, *, only: str | None) -> None:
    args = [] if name == "version" else ["--help"]
    done = subprocess.run(
        [sys.executable, "-c", PROBE.format(only=only, name=name), *args],
        capture_output=True,
        check=False,
    )
    if done.returncode != 0:
        raise RuntimeError(f"wow {name} failed: {done.stderr.decode()[-500:]}")


def run() -> None:
    for name in COMMANDS:
        sides: dict[str, Callable[[], None]] = {
            "reference": functools.partial(_start, name, only=None),
            "ours": functools.partial(_start, name, only=name),
        }
        times = interleaved(sides, repeat=max(REPEAT, 7))
        report_pair(
            f"cli start, wow {name}", times["ours"], times["reference"], "uv run python -m bench cli_start"
        )


if __name__ == "__main__":
    run()
