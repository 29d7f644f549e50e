"""Fault campaign: bit-flipped and truncated shows, into the show store (over REST) and into the agent's
player (what a vessel does with what it fetched). 0 accepted."""

from __future__ import annotations

import base64
import random
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from wow_planner.compile.audio import AudioContext
from wow_planner.compile.compiler import Compiler
from wow_proto.project import Project
from wow_proto.show_codec import decode_show, encode_show
from wow_showstore.app import create_app
from wow_vessel.agent.player import ShowPlayer, ShowRejectedError

from tests.support.auth import VIEWER, showstore_settings
from tests.support.campaign import figure
from tests.support.projects import project

pytestmark = pytest.mark.integration
TOKEN = {"Authorization": "Bearer test-token-123"}
FLIPS = 120
CUTS = 40


def _variants(raw: bytes, seed: int = 7) -> list[tuple[str, bytes]]:
    """Single-bit flips anywhere in the file, and cuts at any length: none is the show."""
    rng = random.Random(seed)
    out = []
    for _ in range(FLIPS):
        i = rng.randrange(len(raw))
        flipped = bytearray(raw)
        flipped[i] ^= 1 << rng.randrange(8)
        out.append((f"flip byte {i}", bytes(flipped)))
    for _ in range(CUTS):
        n = rng.randrange(len(raw))
        out.append((f"cut at {n}", raw[:n]))
    return out


@pytest.fixture(scope="module")
def compiled() -> tuple[dict[str, object], bytes]:
    doc = project(3, 10.0).model_dump(mode="json")
    raw = encode_show(Compiler().compile(Project.model_validate(doc), AudioContext.silence()).show)
    return doc, raw


@pytest.fixture
def store(tmp_path: Path, redis_url: str, unique: str) -> Iterator[TestClient]:
    with TestClient(create_app(showstore_settings(tmp_path, redis_url, unique)), headers=VIEWER) as c:
        yield c


def _same_show(bad: bytes, raw: bytes) -> bool:
    """A flip in deflate's slack (a code that is never used, padding) decodes to the very same show: that
    is not damage, and the content hash says so. Anything else that decodes is."""
    try:
        return decode_show(bad, verify=True) == decode_show(raw, verify=True)
    except ValueError:
        return False


def test_the_agent_refuses_every_damaged_show(compiled: tuple[dict[str, object], bytes]) -> None:
    _, raw = compiled
    good = ShowPlayer.from_bytes(raw, "vessel-01")
    accepted = 0
    variants = _variants(raw)
    for name, bad in variants:
        try:
            ShowPlayer.from_bytes(bad, "vessel-01", good.content_hash)
        except ShowRejectedError:
            continue
        if _same_show(bad, raw):
            continue
        accepted += 1
        print(f"ACCEPTED {name}")
    figure("tampered shows into the agent", len(variants), accepted)
    assert accepted == 0


def test_the_show_store_refuses_every_damaged_show(
    store: TestClient, compiled: tuple[dict[str, object], bytes]
) -> None:
    doc, raw = compiled
    assert store.post("/v1/projects", json=doc, headers=TOKEN).status_code == 201
    accepted = server_errors = 0
    variants = [(name, bad) for name, bad in _variants(raw) if not _same_show(bad, raw)]
    for name, bad in variants:
        body = {"project_revision": 1, "show": base64.b64encode(bad).decode()}
        resp = store.post(f"/v1/projects/{doc['id']}/shows", json=body, headers=TOKEN)
        server_errors += int(resp.status_code >= 500)
        if resp.status_code < 400:
            accepted += 1
            print(f"ACCEPTED {name}")
    assert store.get(f"/v1/projects/{doc['id']}/shows").json()["shows"] == []  # nothing half-stored
    figure("tampered shows into the show store", len(variants), accepted + server_errors)
    assert accepted == 0 and server_errors == 0
    good = {"project_revision": 1, "show": base64.b64encode(raw).decode()}
    assert store.post(f"/v1/projects/{doc['id']}/shows", json=good, headers=TOKEN).status_code == 201
