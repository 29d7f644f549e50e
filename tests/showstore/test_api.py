"""The show store over REST: project CRUD with history, ETag/If-Match conflicts, immutable shows, bad input,
and nothing lost across a real Redis restart."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from wow_kit.problems import PROBLEM_JSON
from wow_planner.compile.audio import AudioContext
from wow_planner.compile.compiler import Compiler
from wow_proto.project import Project
from wow_proto.show_codec import encode_show
from wow_showstore.app import create_app
from wow_showstore.settings import ShowstoreSettings

from tests.support.auth import NO_AUTH, SIM, VIEWER, showstore_settings
from tests.support.projects import project
from tests.support.redis_server import start_private_redis

pytestmark = pytest.mark.integration
TOKEN = {"Authorization": "Bearer test-token-123"}


def _settings(tmp_path: Path, redis_url: str, unique: str) -> ShowstoreSettings:
    return showstore_settings(tmp_path, redis_url, unique)


@pytest.fixture
def client(tmp_path: Path, redis_url: str, unique: str) -> Iterator[TestClient]:
    with TestClient(create_app(_settings(tmp_path, redis_url, unique)), headers=VIEWER) as c:
        yield c


def _doc(name: str = "first") -> dict[str, Any]:
    doc = project(3, 10.0).model_dump(mode="json")
    doc["name"] = name
    return doc


def test_create_read_update_with_history(client: TestClient) -> None:
    doc = _doc()
    created = client.post("/v1/projects", json=doc, headers=TOKEN)
    assert created.status_code == 201 and created.headers["etag"] == '"r1"'
    assert client.post("/v1/projects", json=doc, headers=TOKEN).status_code == 409
    got = client.get(f"/v1/projects/{doc['id']}")
    assert got.json()["name"] == "first" and got.headers["etag"] == '"r1"'
    doc["name"] = "second"
    updated = client.put(f"/v1/projects/{doc['id']}", json=doc, headers=TOKEN | {"If-Match": '"r1"'})
    assert updated.status_code == 200 and updated.headers["etag"] == '"r2"'
    revs = client.get(f"/v1/projects/{doc['id']}/revisions").json()["revisions"]
    assert [(r["revision"], r["name"]) for r in revs] == [(1, "first"), (2, "second")]
    assert client.get(f"/v1/projects/{doc['id']}/revisions/1").json()["name"] == "first"
    listed = client.get("/v1/projects").json()["projects"]
    assert [(p["id"], p["revision"]) for p in listed] == [(doc["id"], 2)]


def test_two_tabs_never_silently_overwrite_each_other(client: TestClient) -> None:
    doc = _doc()
    client.post("/v1/projects", json=doc, headers=TOKEN)
    tab_a, tab_b = dict(doc, name="from tab A"), dict(doc, name="from tab B")
    ok = client.put(f"/v1/projects/{doc['id']}", json=tab_a, headers=TOKEN | {"If-Match": '"r1"'})
    assert ok.status_code == 200
    stale = client.put(f"/v1/projects/{doc['id']}", json=tab_b, headers=TOKEN | {"If-Match": '"r1"'})
    assert stale.status_code == 412 and stale.headers["etag"] == '"r2"'
    assert stale.headers["content-type"].startswith(PROBLEM_JSON)
    assert client.get(f"/v1/projects/{doc['id']}").json()["name"] == "from tab A"
    missing = client.put(f"/v1/projects/{doc['id']}", json=tab_b, headers=TOKEN)
    assert missing.status_code == 428
    gone = client.delete(f"/v1/projects/{doc['id']}", headers=TOKEN | {"If-Match": '"r2"'})
    assert gone.status_code == 204 and client.get(f"/v1/projects/{doc['id']}").status_code == 404


def test_bad_input_is_refused_with_problems(client: TestClient) -> None:
    doc = _doc()
    doc["duration_s"] = -1
    bad = client.post("/v1/projects", json=doc, headers=TOKEN)
    assert bad.status_code == 422 and any(e["pointer"] == "/duration_s" for e in bad.json()["errors"])
    assert client.post("/v1/projects", json=_doc(), headers=NO_AUTH).status_code == 401
    assert client.post("/v1/projects", json=_doc()).status_code == 403  # a viewer
    assert client.get("/v1/projects", headers=NO_AUTH).status_code == 401
    other = _doc()
    client.post("/v1/projects", json=other, headers=TOKEN)
    wrong_id = dict(other, id="00000000-0000-4000-8000-0000000000ff")
    resp = client.put(f"/v1/projects/{other['id']}", json=wrong_id, headers=TOKEN | {"If-Match": '"r1"'})
    assert resp.status_code == 422
    upload = {"project_revision": 1, "show": "bm90IGEgc2hvdw=="}
    assert client.post(f"/v1/projects/{other['id']}/shows", json=upload, headers=TOKEN).status_code == 422


def _compiled(doc: dict[str, Any]) -> bytes:
    return encode_show(Compiler().compile(Project.model_validate(doc), AudioContext.silence()).show)


def test_shows_are_immutable_and_content_addressed(client: TestClient) -> None:
    import base64

    doc = _doc()
    client.post("/v1/projects", json=doc, headers=TOKEN)
    raw = _compiled(doc)
    body = {"project_revision": 1, "show": base64.b64encode(raw).decode()}
    stored = client.post(f"/v1/projects/{doc['id']}/shows", json=body, headers=TOKEN)
    assert stored.status_code == 201
    meta = stored.json()
    again = client.post(f"/v1/projects/{doc['id']}/shows", json=body | {"project_revision": 1}, headers=TOKEN)
    assert again.json()["stored_at"] == meta["stored_at"]  # the first record stands
    assert client.get(f"/v1/shows/{meta['content_hash']}/file").content == raw
    assert [s["content_hash"] for s in client.get(f"/v1/projects/{doc['id']}/shows").json()["shows"]] == [
        meta["content_hash"]
    ]
    assert (
        client.post(
            f"/v1/projects/{doc['id']}/shows", json=body | {"project_revision": 7}, headers=TOKEN
        ).status_code
        == 404
    )


def test_nothing_is_lost_across_a_redis_restart(tmp_path: Path, unique: str) -> None:
    import base64

    redis = start_private_redis(tmp_path / "redis")
    try:
        doc = _doc()
        raw = _compiled(doc)
        with TestClient(create_app(_settings(tmp_path, redis.url, unique)), headers=VIEWER) as c:
            c.post("/v1/projects", json=doc, headers=TOKEN)
            c.put(
                f"/v1/projects/{doc['id']}", json=dict(doc, name="v2"), headers=TOKEN | {"If-Match": '"r1"'}
            )
            body = {"project_revision": 2, "show": base64.b64encode(raw).decode()}
            digest = c.post(f"/v1/projects/{doc['id']}/shows", json=body, headers=TOKEN).json()[
                "content_hash"
            ]
        redis.restart()
        with TestClient(create_app(_settings(tmp_path, redis.url, unique)), headers=VIEWER) as c:
            got = c.get(f"/v1/projects/{doc['id']}")
            assert got.json()["name"] == "v2" and got.headers["etag"] == '"r2"'
            assert len(c.get(f"/v1/projects/{doc['id']}/revisions").json()["revisions"]) == 2
            assert c.get(f"/v1/shows/{digest}").json()["project_revision"] == 2
            assert c.get(f"/v1/shows/{digest}/file").content == raw
    finally:
        redis.stop()


def test_bundles_round_trip_and_bad_ones_leave_no_trace(tmp_path: Path, redis_url: str, unique: str) -> None:
    import base64
    import hashlib
    import io
    import zipfile

    audio = b"RIFF fake master audio " * 100
    audio_id = hashlib.sha256(audio).hexdigest()
    doc = _doc("bundled")
    doc["audio"] = {"audio_id": audio_id, "filename": "master.wav"}
    raw = _compiled(doc)
    with TestClient(create_app(_settings(tmp_path / "a", redis_url, unique + "a")), headers=VIEWER) as a:
        a.post("/v1/projects", json=doc, headers=TOKEN)
        assert a.put(f"/v1/audio/{audio_id}", content=audio, headers=TOKEN).status_code == 204
        assert a.put(f"/v1/audio/{'0' * 64}", content=audio, headers=TOKEN).status_code == 422
        body = {"project_revision": 1, "show": base64.b64encode(raw).decode()}
        digest = a.post(f"/v1/projects/{doc['id']}/shows", json=body, headers=TOKEN).json()["content_hash"]
        zipped = a.get(f"/v1/projects/{doc['id']}/bundle")
        assert zipped.status_code == 200 and zipped.headers["content-type"] == "application/zip"
    with TestClient(create_app(_settings(tmp_path / "b", redis_url, unique + "b")), headers=VIEWER) as b:
        broken = io.BytesIO()
        with zipfile.ZipFile(io.BytesIO(zipped.content)) as src, zipfile.ZipFile(broken, "w") as dst:
            for item in src.infolist():
                data = src.read(item)
                dst.writestr(item, data[:-1] + b"x" if item.filename.startswith("shows/") else data)
        bad = b.post("/v1/bundles", content=broken.getvalue(), headers=TOKEN)
        assert bad.status_code == 422 and "does not verify" in bad.json()["detail"]
        assert b.get("/v1/projects").json()["projects"] == []  # nothing half-imported
        assert b.post("/v1/bundles", content=b"not a zip", headers=TOKEN).status_code == 422
        ok = b.post("/v1/bundles", content=zipped.content, headers=TOKEN)
        assert ok.status_code == 201 and ok.json()["name"] == "bundled"
        assert b.get(f"/v1/audio/{audio_id}").content == audio
        assert b.get(f"/v1/shows/{digest}/file").content == raw
        assert b.post("/v1/bundles", content=zipped.content, headers=TOKEN).status_code == 409


def test_a_stored_show_announces_itself_and_carries_its_sitl_verdict(
    tmp_path: Path, redis_url: str, mqtt_url: str, unique: str
) -> None:
    import base64

    from wow_proto.events import Event, ShowStored
    from wow_proto.examples import sim_validation
    from wow_proto.store import StoredShow

    from tests.support.mqtt import TestClient as MqttClient

    listener = MqttClient(mqtt_url)
    listener.subscribe("wow/v1/events/showstore/show-stored")
    settings = _settings(tmp_path, redis_url, unique).model_copy(update={"mqtt_url": mqtt_url})
    try:
        with TestClient(create_app(settings), headers=VIEWER) as c:
            doc = _doc()
            c.post("/v1/projects", json=doc, headers=TOKEN)
            import time

            time.sleep(0.5)  # the service's broker connection comes up in the background
            body = {"project_revision": 1, "show": base64.b64encode(_compiled(doc)).decode()}
            meta = StoredShow.model_validate(
                c.post(f"/v1/projects/{doc['id']}/shows", json=body, headers=TOKEN).json()
            )
            event = Event.model_validate_json(listener.expect(5).payload)
            assert isinstance(event.data, ShowStored) and event.data.content_hash == meta.content_hash
            assert meta.sim is None
            verdict = sim_validation().model_dump(mode="json")
            sim_path = f"/v1/shows/{meta.content_hash}/sim"
            assert c.put(sim_path, json=verdict, headers=NO_AUTH).status_code == 401
            # The finding: any holder of the API token could mark a show as passed. Only the sim role may.
            assert c.put(sim_path, json=verdict, headers=TOKEN).status_code == 403
            put = c.put(f"/v1/shows/{meta.content_hash}/sim", json=verdict, headers=SIM)
            assert put.status_code == 200
            got = StoredShow.model_validate(c.get(f"/v1/shows/{meta.content_hash}").json())
            assert got.sim is not None and got.sim.passed and got.stored_at == meta.stored_at
            bad = c.put(f"/v1/shows/{meta.content_hash}/sim", json={"passed": "maybe"}, headers=SIM)
            assert bad.status_code == 422
            missing = c.put(f"/v1/shows/{'0' * 64}/sim", json=verdict, headers=SIM)
            assert missing.status_code == 404
    finally:
        listener.close()


def test_a_project_named_in_any_script_exports_its_bundle_under_that_name(client: TestClient) -> None:
    """A header is Latin-1: a name in Japanese, or with a quote or a line break in it, once made a 500."""
    from urllib.parse import unquote

    name = '水の祭り "2027"\r\nX-Injected: 1'
    doc = _doc(name)
    assert client.post("/v1/projects", json=doc, headers=TOKEN).status_code == 201
    got = client.get(f"/v1/projects/{doc['id']}/bundle")
    assert got.status_code == 200 and "x-injected" not in got.headers
    disposition = got.headers["content-disposition"]
    assert unquote(disposition.split("filename*=UTF-8''", 1)[1]) == f"{name}.wowbundle.zip"
