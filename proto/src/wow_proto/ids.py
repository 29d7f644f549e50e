"""Identifiers that appear in topics, URLs and files. Each is checked when it is built."""

from __future__ import annotations

import re
from typing import Annotated

from pydantic import StringConstraints

VESSEL_ID_PATTERN = r"^[a-z0-9][a-z0-9_-]{0,31}$"
"""Lower-case, at most 32 chars, no MQTT wildcards or separators, so it is safe as a topic level."""

SERVICE_NAME_PATTERN = r"^[a-z][a-z0-9-]{0,31}$"
EVENT_KIND_PATTERN = r"^[a-z][a-z0-9-]{0,47}$"
SHA256_PATTERN = r"^[0-9a-f]{64}$"
OBJECT_ID_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"
NONCE_PATTERN = r"^[0-9a-f]{16,64}$"

VesselId = Annotated[str, StringConstraints(pattern=VESSEL_ID_PATTERN)]
ServiceName = Annotated[str, StringConstraints(pattern=SERVICE_NAME_PATTERN)]
EventKind = Annotated[str, StringConstraints(pattern=EVENT_KIND_PATTERN)]
Sha256Hex = Annotated[str, StringConstraints(pattern=SHA256_PATTERN)]
ObjectId = Annotated[str, StringConstraints(pattern=OBJECT_ID_PATTERN)]
"""Project, show, clip and job identifiers."""
Nonce = Annotated[str, StringConstraints(pattern=NONCE_PATTERN)]

_VESSEL_RE = re.compile(VESSEL_ID_PATTERN)
_SERVICE_RE = re.compile(SERVICE_NAME_PATTERN)
_EVENT_RE = re.compile(EVENT_KIND_PATTERN)


class InvalidIdError(ValueError):
    """An identifier does not match its pattern."""


def _check(value: str, regex: re.Pattern[str], what: str) -> str:
    if not isinstance(value, str) or not regex.fullmatch(value):
        raise InvalidIdError(f"invalid {what} {value!r}: must match {regex.pattern}")
    return value


def check_vessel_id(value: str) -> str:
    return _check(value, _VESSEL_RE, "vessel id")


def check_service_name(value: str) -> str:
    return _check(value, _SERVICE_RE, "service name")


def check_event_kind(value: str) -> str:
    return _check(value, _EVENT_RE, "event kind")


def vessel_ids(count: int) -> list[str]:
    """The default fleet naming: vessel-01 … vessel-NN (zero-padded to at least two digits)."""
    width = max(2, len(str(count)))
    return [f"vessel-{i:0{width}d}" for i in range(1, count + 1)]
