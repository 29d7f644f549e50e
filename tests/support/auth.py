"""Role tokens the service tests use: clients read with the viewer's token unless a test sends another."""

from __future__ import annotations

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
