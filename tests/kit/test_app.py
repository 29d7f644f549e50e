"""The app factory: ops endpoints, problem+json, bearer auth, against the real Redis and Mosquitto."""

from __future__ import annotations

import time
from collections.abc import Iterator

import pytest
from fastapi import APIRouter
from fastapi.testclient import TestClient
from pydantic import BaseModel, Field
from wow_audio.settings import AudioSettings
from wow_cli.stack.plan import BODY_LIMITS_MB
from wow_kit.app import create_service_app
from wow_kit.auth import Authorized
from wow_kit.problems import PROBLEM_JSON
from wow_kit.settings import ServiceSettings
from wow_operator.settings import OperatorSettings
from wow_planner.settings import PlannerSettings
from wow_showstore.settings import ShowstoreSettings
from wow_telemetry.settings import TelemetrySettings

SERVICES: dict[str, type[ServiceSettings]] = {
    "audio": AudioSettings,
    "planner": PlannerSettings,
    "showstore": ShowstoreSettings,
    "telemetry": TelemetrySettings,
    "operator": OperatorSettings,
}


class Body(BaseModel):
    name: str
    count: int = Field(gt=0)
    items: list[float]


def _router() -> APIRouter:
    router = APIRouter()

    @router.post("/v1/things")
    async def create(body: Body, _who: Authorized) -> dict[str, str]:
        return {"name": body.name}

    @router.get("/v1/boom")
    async def boom() -> None:
        raise RuntimeError("kaput")

    return router


@pytest.fixture
def client(redis_url: str, mqtt_url: str) -> Iterator[TestClient]:
    settings = PlannerSettings(dev_mode=True, redis_url=redis_url, mqtt_url=mqtt_url, api_token="tok-123")
    app = create_service_app(settings, routers=[_router()])
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


def _wait_ready(client: TestClient) -> dict[str, object]:
    deadline = time.monotonic() + 10
    while True:
        resp = client.get("/readyz")
        if resp.status_code == 200 or time.monotonic() > deadline:
            return dict(resp.json())
        time.sleep(0.05)


@pytest.mark.integration
def test_health_ready_and_metrics(client: TestClient) -> None:
    assert client.get("/healthz").json() == {"status": "ok", "service": "planner"}
    ready = _wait_ready(client)
    assert ready["ready"] is True
    checks = ready["checks"]
    assert isinstance(checks, dict)
    assert set(checks) == {"redis", "mqtt"}
    metrics = client.get("/metrics").text
    assert "wow_http_requests_total" in metrics
    assert "wow_mqtt_connected 1.0" in metrics


def test_readyz_reports_a_dead_redis() -> None:
    settings = PlannerSettings(dev_mode=True, redis_url="redis://127.0.0.1:1/0", mqtt_url=None)
    with TestClient(create_service_app(settings)) as c:
        resp = c.get("/readyz")
    assert resp.status_code == 503
    assert resp.json()["checks"]["redis"]["ok"] is False


@pytest.mark.integration
def test_malformed_body_is_422_problem_json_with_pointer(client: TestClient) -> None:
    resp = client.post(
        "/v1/things",
        json={"name": "x", "count": 0, "items": [1, "a"]},
        headers={"Authorization": "Bearer tok-123"},
    )
    assert resp.status_code == 422
    assert resp.headers["content-type"].startswith(PROBLEM_JSON)
    problem = resp.json()
    pointers = {e["pointer"] for e in problem["errors"]}
    assert pointers == {"/count", "/items/1"}
    assert problem["status"] == 422


@pytest.mark.integration
def test_unparseable_json_is_422_problem_json(client: TestClient) -> None:
    resp = client.post(
        "/v1/things",
        content=b"{nope",
        headers={"Authorization": "Bearer tok-123", "Content-Type": "application/json"},
    )
    assert resp.status_code == 422
    assert resp.headers["content-type"].startswith(PROBLEM_JSON)


@pytest.mark.integration
@pytest.mark.parametrize("header", [None, "Bearer wrong", "Basic tok-123"])
def test_mutation_needs_the_token(client: TestClient, header: str | None) -> None:
    headers = {"Authorization": header} if header else {}
    resp = client.post("/v1/things", json={"name": "x", "count": 1, "items": []}, headers=headers)
    assert resp.status_code == 401
    assert resp.headers["content-type"].startswith(PROBLEM_JSON)
    assert resp.headers["www-authenticate"].startswith("Bearer")


@pytest.mark.integration
def test_token_grants_the_mutation(client: TestClient) -> None:
    resp = client.post(
        "/v1/things", json={"name": "x", "count": 1, "items": []}, headers={"Authorization": "Bearer tok-123"}
    )
    assert resp.status_code == 200


@pytest.mark.integration
def test_unknown_route_and_crash_are_problem_json(client: TestClient) -> None:
    missing = client.get("/v1/nothing-here")
    assert missing.status_code == 404
    assert missing.headers["content-type"].startswith(PROBLEM_JSON)
    crash = client.get("/v1/boom")
    assert crash.status_code == 500
    assert crash.json()["title"] == "Internal Server Error"
    assert "kaput" not in crash.text


@pytest.mark.integration
def test_problem_instance_keeps_the_gateway_prefix(client: TestClient) -> None:
    resp = client.get("/v1/nothing-here", headers={"x-forwarded-prefix": "/api/planner"})
    assert resp.json()["instance"] == "/api/planner/v1/nothing-here"


def test_a_body_over_the_limit_is_refused_declared_or_streamed(redis_url: str, mqtt_url: str) -> None:
    """FastAPI reads a body before it checks the token: without a limit on what streams in, a chunked body
    (no Content-Length) from anyone at all would be read whole into memory."""
    settings = PlannerSettings(
        dev_mode=True, redis_url=redis_url, mqtt_url=mqtt_url, api_token="tok-123", max_body_mb=1
    )

    def chunks(n: int) -> Iterator[bytes]:
        yield b'{"name": "x", "count": 1, "items": [0'
        for _ in range(n):
            yield b", 0" * 50_000  # 150 kB
        yield b"]}"

    auth = {"Authorization": "Bearer tok-123"}
    with TestClient(create_service_app(settings, routers=[_router()]), raise_server_exceptions=False) as c:
        streamed = c.post("/v1/things", content=chunks(100), headers={"content-type": "application/json"})
        assert streamed.status_code == 413 and streamed.headers["content-type"].startswith(PROBLEM_JSON)
        assert streamed.json()["title"] == "Payload Too Large" and streamed.json()["type"].endswith(
            "/too-large"
        )
        declared = c.post("/v1/things", content=b" " * (1024 * 1024 + 1), headers=auth)
        assert declared.status_code == 413 and "at most 1048576" in declared.json()["detail"]
        small = c.post("/v1/things", content=chunks(3), headers={"content-type": "application/json", **auth})
        assert small.status_code == 200 and small.json() == {"name": "x"}


def test_each_service_takes_the_bodies_the_gateway_lets_through() -> None:
    for name, settings_cls in SERVICES.items():
        assert settings_cls(dev_mode=True).max_body_bytes == BODY_LIMITS_MB[name] * 1024 * 1024, name
