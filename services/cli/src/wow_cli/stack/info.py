"""Where a running embedded stack is: ``wow up`` writes ``stack.json`` in its data directory, and the other
commands (console, stage, fault, report) read it, so nobody copies ports and tokens by hand."""

from __future__ import annotations

import os
from pathlib import Path

from pydantic import BaseModel, ConfigDict

from wow_cli.stack.credentials import StackCredentials, load_or_create

STACK_FILE = "stack.json"


class StackInfo(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    urls: dict[str, str]
    """Service name → base URL (plus studio and mqtt)."""
    pid: int


def write_stack_info(data_dir: Path, urls: dict[str, str]) -> None:
    path = data_dir / STACK_FILE
    tmp = path.with_suffix(".part")
    tmp.write_text(StackInfo(urls=urls, pid=os.getpid()).model_dump_json(indent=2))
    tmp.replace(path)


def read_stack(data_dir: Path) -> tuple[StackInfo, StackCredentials] | None:
    """The stack running from data_dir, or None when none was started there."""
    path = data_dir / STACK_FILE
    if not path.exists():
        return None
    return StackInfo.model_validate_json(path.read_text()), load_or_create(data_dir / "credentials.json")


def service_url(data_dir: Path, name: str, default: str) -> str:
    found = read_stack(data_dir)
    return found[0].urls.get(name, default) if found else default


def api_token(data_dir: Path) -> str:
    found = read_stack(data_dir)
    return found[1].api_token if found else ""
