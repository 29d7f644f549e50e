"""The vessel agent runs on a Raspberry Pi: its dependency closure must stay free of shore packages."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[2]
FORBIDDEN = {"librosa", "cvxpy", "fastapi", "numba", "uvicorn", "starlette", "wow-kit"}


def _closure(lock: dict[str, Any], root: str) -> set[str]:
    packages = {p["name"]: p for p in lock["package"]}
    seen: set[str] = set()
    stack = [root]
    while stack:
        name = stack.pop()
        if name in seen:
            continue
        seen.add(name)
        for dep in packages[name].get("dependencies", []):
            stack.append(dep["name"])
    return seen


def test_vessel_agent_pulls_in_no_shore_dependencies() -> None:
    lock = tomllib.loads((REPO / "uv.lock").read_text())
    closure = _closure(lock, "wow-vessel-agent")
    assert "paho-mqtt" in closure
    assert "osqp" in closure
    assert not closure & FORBIDDEN, closure & FORBIDDEN


def test_the_shore_cli_does_pull_them_so_the_check_is_live() -> None:
    lock = tomllib.loads((REPO / "uv.lock").read_text())
    assert "fastapi" in _closure(lock, "wow-cli")
