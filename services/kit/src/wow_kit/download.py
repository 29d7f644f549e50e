"""A download's Content-Disposition, for any file name a user typed (RFC 6266, with RFC 5987's filename*)."""

from __future__ import annotations

import re
from urllib.parse import quote

_UNSAFE = re.compile(r"[^A-Za-z0-9._ -]")


def attachment(filename: str) -> dict[str, str]:
    """The header that saves the body as filename. Header values are Latin-1 and a quote or a line break
    would end the value or the header, so the plain filename is an ASCII stand-in and the real name goes
    percent-encoded in filename*, which every current browser prefers."""
    plain = _UNSAFE.sub("_", filename).strip() or "download"
    value = f'attachment; filename="{plain}"'
    if filename and plain != filename:
        value += f"; filename*=UTF-8''{quote(filename, safe='')}"
    return {"Content-Disposition": value}
