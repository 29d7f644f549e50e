"""Credentials of an embedded stack, generated once per data directory and kept there (mode 0600).

Every vessel has a broker password of its own, so a credential taken from one boat speaks only for that
boat. The API has one token per role (see wow_kit.auth): the operator, the Studio's author, read-only
viewers, and the SITL worker that alone may write a show's simulation verdict.
"""

from __future__ import annotations

import json
import os
import secrets
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field


def _token() -> str:
    return secrets.token_urlsafe(24)


def _password() -> str:
    return secrets.token_urlsafe(18)


class StackCredentials(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    api_token: str = Field(default_factory=_token, description="The operator role: everything")
    author_token: str = Field(
        default_factory=_token, description="The Studio: projects, audio, compile, preview"
    )
    viewer_token: str = Field(default_factory=_token, description="Read-only")
    sim_token: str = Field(default_factory=_token, description="The SITL worker: writes simulation verdicts")
    shore_password: str = Field(default_factory=_password)
    operator_password: str = Field(default_factory=_password)
    rtk_password: str = Field(default_factory=_password)
    redis_password: str = Field(default_factory=_password)
    signing_key: str = Field(default_factory=lambda: secrets.token_hex(32))
    vessel_passwords: dict[str, str] = Field(default_factory=dict, description="Vessel id → its own password")

    @classmethod
    def generate(cls, vessel_ids: Iterable[str] = ()) -> StackCredentials:
        return cls(vessel_passwords={v: _password() for v in vessel_ids})

    def with_vessels(self, vessel_ids: Iterable[str]) -> StackCredentials:
        """These credentials plus a new password for every vessel that has none yet."""
        missing = {v: _password() for v in vessel_ids if v not in self.vessel_passwords}
        if not missing:
            return self
        return self.model_copy(update={"vessel_passwords": {**self.vessel_passwords, **missing}})

    def without_vessel(self, vessel_id: str) -> StackCredentials:
        """Revoke one vessel (a lost boat): its password is forgotten; a re-added id gets a new one."""
        rest = {k: v for k, v in self.vessel_passwords.items() if k != vessel_id}
        return self.model_copy(update={"vessel_passwords": rest})


def _migrate(raw: dict[str, Any]) -> dict[str, Any]:
    """Files written before per-vessel passwords held one shared `vessel_password`: it is dropped (every
    vessel then gets its own) and any field added since is generated."""
    raw = dict(raw)
    raw.pop("vessel_password", None)
    return raw


def write_secret(path: Path, text: str) -> None:
    """Replace path atomically with text, readable by its owner only (never briefly by anyone else)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.part")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    tmp.replace(path)
    path.chmod(0o600)


def write_secret_json(path: Path, data: dict[str, Any]) -> None:
    write_secret(path, json.dumps(data, indent=2))


def load_or_create(path: Path, vessel_ids: Iterable[str] = ()) -> StackCredentials:
    """The stack's credentials, created on first use; vessels not seen before get their own password."""
    if path.exists():
        raw = json.loads(path.read_text())
        creds = StackCredentials.model_validate(_migrate(raw))
        updated = creds.with_vessels(vessel_ids)
        if updated.model_dump() != raw:
            write_secret_json(path, updated.model_dump())
        return updated
    creds = StackCredentials.generate(vessel_ids)
    write_secret_json(path, creds.model_dump())
    return creds
