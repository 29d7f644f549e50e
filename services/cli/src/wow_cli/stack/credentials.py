"""Credentials of an embedded stack, generated once per data directory and kept there."""

from __future__ import annotations

import json
import os
import secrets
from pathlib import Path

from pydantic import BaseModel, ConfigDict


class StackCredentials(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    api_token: str
    shore_password: str
    operator_password: str
    vessel_password: str
    rtk_password: str
    signing_key: str

    @classmethod
    def generate(cls) -> StackCredentials:
        t = secrets.token_urlsafe
        return cls(
            api_token=t(24),
            shore_password=t(18),
            operator_password=t(12),
            vessel_password=t(18),
            rtk_password=t(18),
            signing_key=secrets.token_hex(32),
        )


def load_or_create(path: Path) -> StackCredentials:
    if path.exists():
        return StackCredentials.model_validate_json(path.read_text())
    creds = StackCredentials.generate()
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as fh:
        json.dump(creds.model_dump(), fh, indent=2)
    return creds
