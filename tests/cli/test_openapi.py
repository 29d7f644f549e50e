"""The Studio's API client is generated from committed OpenAPI documents; they must be what the services
serve today."""

from __future__ import annotations

import json
from pathlib import Path

from wow_cli.openapi import DEFAULT_DIR, documents

ROOT = Path(__file__).resolve().parents[2]


def test_committed_openapi_documents_are_fresh() -> None:
    for name, text in documents().items():
        committed = ROOT / DEFAULT_DIR / f"{name}.json"
        assert committed.exists(), f"run `uv run python -m wow_cli.openapi` ({committed} is missing)"
        assert committed.read_text() == text, f"{committed} is stale: run `uv run python -m wow_cli.openapi`"


def test_the_studio_sees_the_endpoints_it_calls() -> None:
    docs = {name: json.loads(text) for name, text in documents().items()}
    needed = {
        "audio": ["/v1/audio", "/v1/audio/{audio_id}/waveform", "/v1/audio/{audio_id}/file"],
        "planner": ["/v1/preview/packed", "/v1/validate"],
        "showstore": ["/v1/projects", "/v1/projects/{project_id}"],
        "telemetry": ["/v1/fleet", "/v1/fleet/stream"],
        "operator": ["/v1/upload", "/v1/preflight", "/v1/start", "/v1/commands"],
    }
    for service, paths in needed.items():
        assert set(paths) <= set(docs[service]["paths"]), service
