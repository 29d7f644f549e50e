"""Bearer tokens with roles, and capability links for what a browser or a boat fetches without headers.

Roles (one token each, from the settings):
- **operator** (``api_token``): everything; the services use it to call one another.
- **author** (``author_token``): the Studio's authoring: projects, audio, compile, preview.
- **viewer** (``viewer_token``): reads only.
- **sim** (``sim_token``): the SITL worker; the only role that may write a show's simulation verdict.

Every read under /v1 needs a token of any role (or a capability link); /healthz, /readyz, /metrics and
/v1/info stay open. A capability link (``?cap=<expiry>.<mac>``) grants GET of one exact path until its
expiry: an <audio> element, an EventSource and a vessel's show fetch cannot send headers.
"""

from __future__ import annotations

import hashlib
import hmac
from enum import StrEnum
from typing import Annotated

from fastapi import Depends, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

from wow_kit.problems import ProblemError
from wow_kit.settings import ServiceSettings

_bearer = HTTPBearer(auto_error=False, description="A role's API token")
CAP_PARAM = "cap"


class Role(StrEnum):
    OPERATOR = "operator"
    AUTHOR = "author"
    VIEWER = "viewer"
    SIM = "sim"


READERS = frozenset(Role)
AUTHORS = frozenset({Role.AUTHOR, Role.OPERATOR})
OPERATORS = frozenset({Role.OPERATOR})
SIM_WORKERS = frozenset({Role.SIM})
_CHALLENGE = {"WWW-Authenticate": 'Bearer realm="wow"'}


def _tokens(request: Request) -> dict[Role, bytes]:
    s = request.app.state.settings
    out = {Role.OPERATOR: s.api_token.get_secret_value().encode()}
    optional = ((Role.AUTHOR, "author_token"), (Role.VIEWER, "viewer_token"), (Role.SIM, "sim_token"))
    for role, field in optional:
        value = getattr(s, field, None)
        if value is not None and value.get_secret_value():
            out[role] = value.get_secret_value().encode()
    return out


def role_of(request: Request, token: str) -> Role | None:
    """The role whose token this is (compared in constant time, every role tried), or None."""
    found = None
    for role, expected in _tokens(request).items():
        if hmac.compare_digest(token.encode(), expected):
            found = role
    return found


def _require(allowed: frozenset[Role], *, capability: bool = False):  # type: ignore[no-untyped-def]
    def dependency(
        request: Request, creds: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)]
    ) -> Role:
        if creds is None:
            if capability and request.method in ("GET", "HEAD") and _capability_ok(request):
                return Role.VIEWER
            raise ProblemError(401, "Unauthorized", "missing bearer token", slug="auth", headers=_CHALLENGE)
        role = role_of(request, creds.credentials)
        if role is None:
            raise ProblemError(401, "Unauthorized", "invalid bearer token", slug="auth", headers=_CHALLENGE)
        if role not in allowed:
            names = ", ".join(sorted(r.value for r in allowed))
            detail = f"the {role.value} role may not do this ({names} only)"
            raise ProblemError(403, "Forbidden", detail, slug="auth")
        return role

    return dependency


require_reader = _require(READERS, capability=True)
require_author = _require(AUTHORS)
require_operator = _require(OPERATORS)
require_sim = _require(SIM_WORKERS)

Reader = Annotated[Role, Depends(require_reader)]
"""Any role, or a capability link for this exact path (GET)."""
Author = Annotated[Role, Depends(require_author)]
Operator = Annotated[Role, Depends(require_operator)]
SimWorker = Annotated[Role, Depends(require_sim)]
Authorized = Author
"""Kept for routes that any writer may call (author or operator)."""


def service_auth(settings: ServiceSettings) -> dict[str, str]:
    """The header one shore service calls another with: the operator role's token, which it holds."""
    token = settings.api_token.get_secret_value()
    return {"Authorization": f"Bearer {token}"}


# ---- capability links ------------------------------------------------------------------------------------


def link_key(signing_key: str) -> bytes:
    """The key links are signed with: derived from the stack's signing key, never the key itself (a link's
    MAC must not be usable as a command signature)."""
    return hmac.new(signing_key.encode(), b"wow capability link v1", hashlib.sha256).digest()


def mint_capability(path: str, key: bytes, expires_unix_s: int) -> str:
    """The cap value granting GET of path until expires_unix_s [s; Unix time]."""
    mac = hmac.new(key, f"{expires_unix_s}\n{path}".encode(), hashlib.sha256).hexdigest()
    return f"{expires_unix_s}.{mac}"


def check_capability(path: str, cap: str, key: bytes, now_unix_s: float) -> bool:
    expiry, _, mac = cap.partition(".")
    if not expiry.isdigit() or len(mac) != 64 or int(expiry) < now_unix_s:
        return False
    return hmac.compare_digest(mint_capability(path, key, int(expiry)), cap)


def _capability_ok(request: Request) -> bool:
    cap = request.query_params.get(CAP_PARAM)
    settings = request.app.state.settings
    if not cap:
        return False
    key = link_key(settings.signing_key.get_secret_value())
    now = request.app.state.ctx.clock.wall_s()
    return check_capability(local_path(request), cap, key, now)


def local_path(request: Request) -> str:
    """The request's path as this service routes it (without the gateway's root path): what links bind."""
    path: str = request.scope["path"]
    root: str = request.scope.get("root_path", "")
    return path[len(root) :] if root and path.startswith(root) else path
