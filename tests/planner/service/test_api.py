"""The planner over REST against the real Redis: compile jobs, previews, validation, bad input."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from wow_kit.problems import PROBLEM_JSON
from wow_planner.app import create_app
from wow_planner.settings import PlannerSettings
from wow_proto.examples import audio_analysis
from wow_proto.planner import PreviewPacked, PreviewResponse
from wow_proto.show_codec import decode_show

from tests.support.auth import NO_AUTH, ROLE_TOKENS, VIEWER
from tests.support.projects import clip, project

pytestmark = pytest.mark.integration
TOKEN = {"Authorization": "Bearer test-token-123"}


def settings(tmp_path: Path, redis_url: str, unique: str, **over: object) -> PlannerSettings:
    base: dict[str, object] = {
        "dev_mode": True,
        "api_token": "test-token-123",
        **ROLE_TOKENS,
        "redis_url": redis_url,
        "mqtt_url": None,
        "data_dir": tmp_path / "data",
        "redis_prefix": f"wowtest-{unique}",
        "claim_idle_s": 2.0,
    }
    return PlannerSettings(**(base | over))  # type: ignore[arg-type]


@pytest.fixture
def client(tmp_path: Path, redis_url: str, unique: str) -> Iterator[TestClient]:
    with TestClient(create_app(settings(tmp_path, redis_url, unique, max_body_mb=2)), headers=VIEWER) as c:
        yield c


def _doc(**tracks: list[dict[str, Any]]) -> dict[str, Any]:
    light = [clip("red", 0, 10, {"effect": {"kind": "solid", "color": "#ff0000"}})]
    return project(4, 20.0, light=tracks.pop("light", light), **tracks).model_dump(mode="json")


def _wait(client: TestClient, job_id: str, timeout_s: float = 60) -> dict[str, Any]:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        status = client.get(f"/v1/jobs/{job_id}").json()
        if status["state"] in ("done", "failed"):
            return dict(status)
        time.sleep(0.05)
    raise AssertionError("job did not finish")


def test_compile_job_produces_a_downloadable_verified_show(client: TestClient) -> None:
    body = {"project": _doc(), "analysis": audio_analysis().model_dump(mode="json")}
    resp = client.post("/v1/compile", json=body, headers=TOKEN)
    assert resp.status_code == 202 and resp.json()["state"] == "queued"
    status = _wait(client, resp.json()["job_id"])
    assert status["state"] == "done", status
    result = client.get(f"/v1/jobs/{status['job_id']}/result").json()
    assert result["content_hash"] == status["result_id"] and result["report"]["ok"]
    raw = client.get(f"/v1/shows/{result['content_hash']}")
    assert raw.status_code == 200 and len(raw.content) == result["size_bytes"]
    show = decode_show(raw.content)  # verifies the content hash
    assert show.header.content_hash == result["content_hash"] and len(show.vessels) == 4


def test_compile_needs_the_token_and_exactly_one_project(client: TestClient) -> None:
    assert client.post("/v1/compile", json={"project": _doc()}, headers=NO_AUTH).status_code == 401
    assert client.post("/v1/compile", json={"project": _doc()}).status_code == 403  # a viewer
    assert client.post("/v1/validate", json={"project": _doc()}, headers=NO_AUTH).status_code == 401
    resp = client.post("/v1/compile", json={}, headers=TOKEN)
    assert resp.status_code == 422 and resp.headers["content-type"].startswith(PROBLEM_JSON)
    assert client.get("/v1/jobs/00000000-0000-4000-8000-000000000000").status_code == 404


def test_a_bad_document_gets_422_with_the_path_of_the_bad_field(client: TestClient) -> None:
    doc = _doc()
    doc["tracks"]["light"][0]["params"]["effect"]["color"] = "red"
    resp = client.post("/v1/validate", json={"project": doc})
    assert resp.status_code == 422 and resp.headers["content-type"].startswith(PROBLEM_JSON)
    pointers = [e["pointer"] for e in resp.json()["errors"]]
    assert any(p.startswith("/project/tracks/light/0/params/effect") for p in pointers), pointers


def test_oversized_bodies_get_413(client: TestClient) -> None:
    body = b"{}" + b" " * (3 * 1024 * 1024)
    resp = client.post("/v1/preview", content=body, headers={"content-type": "application/json"})
    assert resp.status_code == 413 and resp.headers["content-type"].startswith(PROBLEM_JSON)


def test_preview_is_decimated_and_follows_an_edit(client: TestClient) -> None:
    body: dict[str, Any] = {"project": _doc(), "t0_s": 2.0, "t1_s": 4.0, "rate_hz": 5.0}
    first = client.post("/v1/preview", json=body).json()
    assert first["t_s"] == [2.0, 2.2, 2.4, 2.6, 2.8, 3.0, 3.2, 3.4, 3.6, 3.8, 4.0]
    assert len(first["vessels"]) == 4 and first["vessels"][0]["rgb"][0] == [[255, 0, 0]] * 3
    body["project"]["tracks"]["light"][0]["params"]["effect"]["color"] = "#0000ff"
    body["vessels"] = [1]
    second = client.post("/v1/preview", json=body).json()
    assert [v["vessel_id"] for v in second["vessels"]] == ["vessel-02"]
    assert second["vessels"][0]["rgb"][0] == [[0, 0, 255]] * 3


def test_packed_preview_holds_the_same_samples_as_the_list_form(client: TestClient) -> None:
    body: dict[str, Any] = {"project": _doc(), "t0_s": 1.0, "t1_s": 3.0, "rate_hz": 4.0, "vessels": [0, 2]}
    lists = PreviewResponse.model_validate(client.post("/v1/preview", json=body).json())
    packed = PreviewPacked.model_validate_json(client.post("/v1/preview/packed", json=body).content)
    assert packed.n_samples == len(lists.t_s) == 9 and packed.vessel_ids == ["vessel-01", "vessel-03"]
    motion = np.frombuffer(packed.motion.data, dtype="<f4").reshape(packed.motion.shape)
    rgb = np.frombuffer(packed.rgb.data, dtype="<u1").reshape(packed.rgb.shape)
    for j, v in enumerate(lists.vessels):
        np.testing.assert_allclose(motion[:, j, 0], v.x_m, atol=1e-3)
        np.testing.assert_allclose(motion[:, j, 1], v.y_m, atol=1e-3)
        np.testing.assert_allclose(motion[:, j, 2], v.heading_rad, atol=1e-3)
        np.testing.assert_allclose(motion[:, j, 3], v.jet_m, atol=1e-3)
        assert rgb[:, j].reshape(-1, 3, 3).tolist() == v.rgb
    assert packed.report == lists.report


def _arrays(p: PreviewPacked) -> tuple[np.ndarray, np.ndarray]:
    motion = np.frombuffer(p.motion.data, dtype="<f4").reshape(p.motion.shape)
    return motion, np.frombuffer(p.rgb.data, dtype="<u1").reshape(p.rgb.shape)


def test_after_an_edit_the_packed_preview_is_a_patch_of_only_what_changed(client: TestClient) -> None:
    lights = [
        clip("red", 0, 10, {"effect": {"kind": "solid", "color": "#ff0000"}}),
        clip("blue", 10, 10, {"effect": {"kind": "solid", "color": "#0000ff"}}),
    ]
    body: dict[str, Any] = {"project": _doc(light=lights), "rate_hz": 10.0}
    first = PreviewPacked.model_validate_json(client.post("/v1/preview/packed", json=body).content)
    assert first.base_preview_id is None and first.runs[0].count == first.n_samples == 201
    body["project"]["tracks"]["light"][1]["params"]["effect"]["color"] = "#00ff00"
    body["base_preview_id"] = first.preview_id
    patch = PreviewPacked.model_validate_json(client.post("/v1/preview/packed", json=body).content)
    assert patch.base_preview_id == first.preview_id and patch.preview_id != first.preview_id
    assert [(r.first, r.count) for r in patch.runs] == [
        (100, 100)
    ]  # the blue clip, 10 s to 20 s, nothing else
    full = PreviewPacked.model_validate_json(
        client.post("/v1/preview/packed", json=body | {"base_preview_id": None}).content
    )
    base_m, base_rgb = _arrays(first)
    m, rgb = _arrays(patch)
    base_m, base_rgb = base_m.copy(), base_rgb.copy()
    base_m[100:200], base_rgb[100:200] = m, rgb
    assert np.array_equal(base_m, _arrays(full)[0]) and np.array_equal(base_rgb, _arrays(full)[1])


def test_a_base_the_planner_lacks_or_another_window_gets_the_whole_preview(client: TestClient) -> None:
    body: dict[str, Any] = {"project": _doc(), "rate_hz": 10.0}
    first = PreviewPacked.model_validate_json(client.post("/v1/preview/packed", json=body).content)
    for change in ({"base_preview_id": "f" * 32}, {"base_preview_id": first.preview_id, "rate_hz": 5.0}):
        again = PreviewPacked.model_validate_json(
            client.post("/v1/preview/packed", json=body | change).content
        )
        assert again.base_preview_id is None and sum(r.count for r in again.runs) == again.n_samples
    resp = client.post("/v1/preview/packed", json=body | {"base_preview_id": "not-an-id"})
    assert resp.status_code == 422 and resp.headers["content-type"].startswith(PROBLEM_JSON)


def test_an_empty_window_is_a_422(client: TestClient) -> None:
    body: dict[str, Any] = {"project": _doc(), "t0_s": 5.0, "t1_s": 2.0}
    for path in ("/v1/preview", "/v1/preview/packed"):
        resp = client.post(path, json=body)
        assert resp.status_code == 422 and resp.headers["content-type"].startswith("application/problem+json")


def test_validate_names_the_clip_that_breaks_the_limits(client: TestClient) -> None:
    fast = clip(
        "spin",
        0,
        20,
        {
            "shape": {"kind": "circle"},
            "scale_m": 30.0,
            "curves": {"rotation_rad": {"keyframes": [{"t_s": 0, "value": 0}, {"t_s": 4, "value": 0.4}]}},
        },
    )
    report = client.post("/v1/validate", json={"project": _doc(motion=[fast])}).json()
    assert not report["ok"]
    assert {v["clip_id"] for v in report["violations"] if v["kind"] == "speed"} == {fast["id"]}


def test_formation_and_transition_previews(client: TestClient) -> None:
    circle = {"shape": {"kind": "circle"}, "scale_m": 10.0}
    f = client.post("/v1/preview/formation", json={"params": circle, "vessel_count": 6, "t_s": [0, 1]}).json()
    assert len(f["x_m"]) == 6 and len(f["x_m"][0]) == 2
    line = {"shape": {"kind": "line"}, "scale_m": 14.0}
    fleet = project(6).fleet.model_dump(mode="json")
    t = client.post(
        "/v1/preview/transition",
        json={
            "start": circle,
            "end": line,
            "fleet": fleet,
            "duration_s": 20.0,
            "transition": {"mode": "lsap"},
        },
    ).json()
    assert t["formation"]["t_s"][0] == 0.0 and t["formation"]["t_s"][-1] == pytest.approx(20.0)
    assert t["report"]["ok"], t["report"]["violations"][:2]


def test_job_progress_goes_out_on_mqtt(tmp_path: Path, redis_url: str, mqtt_url: str, unique: str) -> None:
    from wow_proto.events import Event

    from tests.support.mqtt import TestClient as MqttClient

    listener = MqttClient(mqtt_url)
    listener.subscribe("wow/v1/events/planner/job-progress")
    try:
        with TestClient(
            create_app(settings(tmp_path, redis_url, unique, mqtt_url=mqtt_url)), headers=VIEWER
        ) as client:
            job = client.post("/v1/compile", json={"project": _doc()}, headers=TOKEN).json()["job_id"]
            assert _wait(client, job)["state"] == "done"
            states = []
            deadline = time.monotonic() + 10
            while "done" not in states and time.monotonic() < deadline:
                ev = Event.model_validate_json(listener.expect(5).payload)
                if getattr(ev.data, "job_id", None) == job:
                    states.append(ev.data.state.value)  # type: ignore[union-attr]
    finally:
        listener.close()
    assert states[0] == "queued" and "running" in states and states[-1] == "done"


def test_export_video_renders_a_compiled_show_as_an_mp4(client: TestClient) -> None:
    body = {"project": _doc(), "analysis": audio_analysis().model_dump(mode="json")}
    status = _wait(client, client.post("/v1/compile", json=body, headers=TOKEN).json()["job_id"])
    digest = status["result_id"]
    small = {"width_px": 320, "height_px": 180, "fps": 5}
    assert client.post(f"/v1/shows/{digest}/video", json=small).status_code == 403  # a viewer may not
    assert client.post(f"/v1/shows/{'0' * 64}/video", json=small, headers=TOKEN).status_code == 404
    assert client.post(f"/v1/shows/{digest}/video", json={"width_px": 321}, headers=TOKEN).status_code == 422
    job = client.post(f"/v1/shows/{digest}/video", json=small, headers=TOKEN)
    assert job.status_code == 202 and job.json()["kind"] == "video"
    deadline = time.monotonic() + 120
    while (state := client.get(f"/v1/video-jobs/{job.json()['job_id']}").json())["state"] not in (
        "done",
        "failed",
    ):
        assert time.monotonic() < deadline, state
        time.sleep(0.2)
    assert state["state"] == "done", state
    video = client.get(f"/v1/video-jobs/{job.json()['job_id']}/video")
    assert video.status_code == 200 and video.headers["content-type"] == "video/mp4"
    assert video.content[4:8] == b"ftyp"  # an MP4 container


def test_a_compiled_show_exports_as_skyc_and_vviz(client: TestClient) -> None:
    import io
    import json
    import zipfile

    from wow_proto.skyc import loader_problems

    body = {"project": _doc(), "analysis": audio_analysis().model_dump(mode="json")}
    digest = _wait(client, client.post("/v1/compile", json=body, headers=TOKEN).json()["job_id"])["result_id"]
    skyc = client.get(f"/v1/shows/{digest}/skyc", params={"zone": "brightest"})
    assert skyc.status_code == 200 and skyc.headers["content-type"] == "application/zip"
    assert float(skyc.headers["x-wow-max-error-m"]) <= 0.01 and skyc.headers["x-wow-music"] == "missing"
    assert loader_problems(skyc.content) == []
    with zipfile.ZipFile(io.BytesIO(skyc.content)) as z:
        assert len(json.loads(z.read("show.json"))["swarm"]["drones"]) == 4
    vviz = client.get(f"/v1/shows/{digest}/vviz")
    assert vviz.status_code == 200 and len(vviz.json()["performances"]) == 4
    assert client.get(f"/v1/shows/{digest}/skyc", headers=NO_AUTH).status_code == 401
    assert client.get(f"/v1/shows/{'0' * 64}/skyc").status_code == 404
    for bad in ({"zone": "deck"}, {"tolerance_m": 0}, {"tolerance_m": 5}, {"tolerance_m": "nan"}):
        resp = client.get(f"/v1/shows/{digest}/skyc", params=bad)
        assert resp.status_code == 422 and resp.headers["content-type"] == PROBLEM_JSON, bad


def test_skyc_and_csv_import_as_projects(client: TestClient) -> None:
    from wow_planner.interop.skyc_export import export_skyc
    from wow_proto.planner import ImportedProject
    from wow_proto.show_sampler import Show
    from wow_vessel.sim import testshow

    raw = export_skyc(Show.from_bytes(testshow.build(3)), title="three").raw
    got = client.post("/v1/import/skyc", content=raw, params={"filename": "three.skyc"})
    assert got.status_code == 200, got.text
    imported = ImportedProject.model_validate(got.json())
    assert imported.project.fleet.vessel_count == 3 and imported.project.name == "Imported from three.skyc"
    validated = client.post("/v1/validate", json={"project": imported.project.model_dump(mode="json")})
    assert validated.status_code == 200 and validated.json()["ok"]
    too_many = client.post("/v1/import/skyc", content=raw, params={"fleet": 2})
    assert too_many.status_code == 422 and "the fleet has 2" in too_many.json()["detail"]
    assert client.post("/v1/import/skyc", content=b"not a zip").status_code == 422
    csv = client.post(
        "/v1/import/csv", json={"files": {"a.csv": "0,0,0\n10,4,0\n", "b.csv": "0,0,3\n10,4,3\n"}}
    )
    assert csv.status_code == 200 and csv.json()["project"]["fleet"]["vessel_count"] == 2
    bad = client.post("/v1/import/csv", json={"files": {"a.csv": "0,0,0\n0,1,0\n"}})
    assert bad.status_code == 422 and bad.headers["content-type"] == PROBLEM_JSON
    assert "times must increase" in bad.json()["detail"]
    assert client.post("/v1/import/csv", json={"files": {}}).status_code == 422
    assert (
        client.post("/v1/import/csv", json={"files": {"a.csv": "0,0,0\n"}}, headers=NO_AUTH).status_code
        == 401
    )
