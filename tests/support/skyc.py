"""A .skyc file from a show.json document, for tests of readers and refusals."""

from __future__ import annotations

import io
import json
import zipfile
from typing import Any


def skyc_zip(spec: Any, extra: dict[str, bytes] | None = None, *, show_json: bool = True) -> bytes:
    """A ZIP holding ``show.json`` (unless show_json is False) and any extra members by name."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        if show_json:
            z.writestr("show.json", json.dumps(spec))
        for name, data in (extra or {}).items():
            z.writestr(name, data)
    return buf.getvalue()
