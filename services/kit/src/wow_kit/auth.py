"""Bearer-token auth for mutating endpoints."""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import Depends, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

from wow_kit.problems import ProblemError

_bearer = HTTPBearer(auto_error=False, description="The stack's API token")


def require_token(
    request: Request, creds: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)]
) -> str:
    """Dependency: the request must carry ``Authorization: Bearer <api_token>``. Returns the principal."""
    expected = request.app.state.settings.api_token.get_secret_value()
    challenge = {"WWW-Authenticate": 'Bearer realm="wow"'}
    if creds is None:
        raise ProblemError(401, "Unauthorized", "missing bearer token", slug="auth", headers=challenge)
    if not hmac.compare_digest(creds.credentials.encode(), expected.encode()):
        raise ProblemError(401, "Unauthorized", "invalid bearer token", slug="auth", headers=challenge)
    return "api"


Authorized = Annotated[str, Depends(require_token)]
"""Add a parameter of this type to any mutating route."""
