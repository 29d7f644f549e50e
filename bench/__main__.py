"""Run every benchmark: `uv run python -m bench [name ...]`."""

from __future__ import annotations

import importlib
import sys

from bench.common import machine

BENCHES = [
    "show_file",
    "planner",
    "validity",
    "audio",
    "rhythm",
    "vessel_tick",
    "vessel_sim",
    "compile",
    "ingest",
    "commands",
    "assign_stall",
    "cli_start",
    "process_start",
    "studio",
]


def main(names: list[str]) -> None:
    print(f"machine: {machine()}", flush=True)
    for name in names or BENCHES:
        importlib.import_module(f"bench.{name}").run()


if __name__ == "__main__":
    main(sys.argv[1:])
