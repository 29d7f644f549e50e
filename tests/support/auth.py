"""Role tokens the service tests use: clients read with the viewer's token unless a test sends another."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from wow_showstore.settings import ShowstoreSettings

VIEWER_TOKEN = "viewer-token-123"
VIEWER = {"Authorization": f"Bearer {VIEWER_TOKEN}"}
AUTHOR_TOKEN = "author-token-123"
AUTHOR = {"Authorization": f"Bearer {AUTHOR_TOKEN}"}
SIM_TOKEN = "sim-token-123"
SIM = {"Authorization": f"Bearer {SIM_TOKEN}"}
NO_AUTH = {"Authorization": ""}
"""Overrides a client's default header: the request carries no token at all."""
ROLE_TOKENS = {"viewer_token": VIEWER_TOKEN, "author_token": AUTHOR_TOKEN, "sim_token": SIM_TOKEN}
"""Settings fields for every role but the operator's (api_token)."""


def showstore_settings(tmp_path: Path, redis_url: str, unique: str) -> ShowstoreSettings:
    """A show store on the test Redis, every role's token set, its own key prefix."""
    from wow_showstore.settings import ShowstoreSettings as Settings

    return Settings(
        dev_mode=True,
        api_token="test-token-123",
        **ROLE_TOKENS,  # type: ignore[arg-type]
        redis_url=redis_url,
        mqtt_url=None,
        data_dir=tmp_path / "data",
        redis_prefix=f"wowtest-{unique}",
    )
