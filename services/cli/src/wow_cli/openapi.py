"""Write every service's OpenAPI document for the Studio, whose API client is generated from them.

``python -m wow_cli.openapi [DIR]`` writes ``DIR/<service>.json`` (default ``web/src/api/openapi``); a test
keeps the committed copies equal to what the services serve.
"""

from __future__ import annotations

import importlib
import json
import sys
import typing
from pathlib import Path
from typing import Any

from wow_cli.stack.services import SERVICES

DEFAULT_DIR = Path("web/src/api/openapi")


def service_openapi(module: str) -> dict[str, Any]:
    """The OpenAPI document of one service's app, built with dev settings (nothing is started)."""
    create_app = importlib.import_module(f"{module}.app").create_app
    hint = typing.get_type_hints(create_app)["settings"]
    settings_cls = next(a for a in typing.get_args(hint) if a is not type(None))
    doc: dict[str, Any] = create_app(settings_cls(dev_mode=True)).openapi()
    return doc


def render(doc: dict[str, Any]) -> str:
    return json.dumps(doc, indent=1, sort_keys=True, ensure_ascii=False) + "\n"


def documents() -> dict[str, str]:
    return {s.name: render(service_openapi(s.module)) for s in SERVICES}


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    out = Path(args[0]) if args else DEFAULT_DIR
    out.mkdir(parents=True, exist_ok=True)
    for name, text in documents().items():
        path = out / f"{name}.json"
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
