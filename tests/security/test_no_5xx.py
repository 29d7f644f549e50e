"""Fault campaign: schemathesis over every service's OpenAPI document, valid and invalid inputs, with the
operator's token (so every write is reached), against real Redis and the real broker. 0 server errors.

Examples per operation are bounded so the whole campaign runs in CI; the planner included (it used to time
out: unbounded previews)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from schemathesis import GenerationMode, openapi
from schemathesis.core.result import Ok
from wow_audio.settings import AudioSettings
from wow_cli.stack.ports import free_port
from wow_kit.settings import ServiceSettings
from wow_operator.settings import OperatorSettings
from wow_planner.settings import PlannerSettings
from wow_showstore.settings import ShowstoreSettings
from wow_telemetry.settings import TelemetrySettings

from tests.support.auth import ROLE_TOKENS
from tests.support.campaign import figure

pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.timeout(900)]
TOKEN = "test-token-123"
EXAMPLES = 12
SETTINGS: dict[str, type[ServiceSettings]] = {
    "audio": AudioSettings,
    "planner": PlannerSettings,
    "showstore": ShowstoreSettings,
    "telemetry": TelemetrySettings,
    "operator": OperatorSettings,
}
SKIP = {("GET", "/v1/fleet/stream")}  # server-sent events: an endless response, tested elsewhere
SLOW_REQUEST_S = 35.0
"""Above the longest wait an endpoint may be asked for (wait_s ≤ 30 s), with room for the request itself."""
"""A bounded request finishes well within this even on a loaded 2-core CI machine [s]."""


def _settings(name: str, tmp_path: Path, redis_url: str, mqtt_url: str, unique: str) -> Any:
    common = {
        "dev_mode": True,
        "api_token": TOKEN,
        **ROLE_TOKENS,
        "redis_url": redis_url,
        "mqtt_url": mqtt_url,
        "data_dir": tmp_path / name,
        "redis_prefix": f"wowtest-{unique}-{name}",
    }
    extra: dict[str, Any] = {"warm_up": False} if name == "audio" else {}
    cls = SETTINGS[name]
    # Each service runs alone: its neighbours' default addresses may be a live stack's (`wow up` beside
    # the suite), which would answer this test's requests with its own refusals.
    nowhere = f"http://127.0.0.1:{free_port()}"
    for field in cls.model_fields:
        if field.endswith("_url") and field not in common:
            extra[field] = nowhere
    return cls.model_validate(common | extra)


def _app(name: str) -> Callable[[Any], FastAPI]:
    module = __import__(f"wow_{name}.app", fromlist=["create_app"])
    return module.create_app  # type: ignore[no-any-return]


@pytest.fixture(params=["audio", "planner", "showstore", "telemetry", "operator"])
def service(
    request: pytest.FixtureRequest, tmp_path: Path, redis_url: str, mqtt_url: str, unique: str
) -> Iterator[tuple[str, TestClient]]:
    name = request.param
    app = _app(name)(_settings(name, tmp_path, redis_url, mqtt_url, unique))
    with TestClient(app, raise_server_exceptions=False) as client:
        # A service still starting says so on /readyz (503): fuzz it once it is up, as a client would.
        deadline = time.monotonic() + 60
        while client.get("/readyz").status_code != 200 and time.monotonic() < deadline:
            time.sleep(0.1)
        yield name, client


def _neighbour_down(resp: Any) -> bool:
    """A 503 saying another service is unreachable: true here (each service runs alone), and the honest
    answer; not a failure of the service under test."""
    return bool(resp.status_code == 503 and "unreachable" in resp.json().get("title", ""))


def _fuzz(client: TestClient, op: Any, auth: dict[str, str]) -> tuple[int, list[str], list[str]]:
    """EXAMPLES valid-or-invalid requests at one operation: (tried, server errors, slow answers)."""
    label = f"{op.method.upper()} {op.path}"
    tried = 0
    failures: list[str] = []
    slow: list[str] = []
    strategy = st.one_of(op.as_strategy(GenerationMode.POSITIVE), op.as_strategy(GenerationMode.NEGATIVE))

    @settings(
        max_examples=EXAMPLES,
        deadline=None,
        database=None,
        derandomize=os.environ.get("WOW_FUZZ_RANDOM") != "1",
        suppress_health_check=list(HealthCheck),
    )
    @given(case=strategy)
    def run(case: Any) -> None:
        nonlocal tried
        kwargs = case.as_transport_kwargs(base_url="http://testserver")
        kwargs["headers"] = {**kwargs.get("headers", {}), **auth}
        kwargs.pop("cookies", None)
        if isinstance(kwargs.get("data"), bytes | str):  # raw bodies go as content for httpx
            kwargs["content"] = kwargs.pop("data")
        t0 = time.monotonic()
        resp = client.request(**kwargs)
        took = time.monotonic() - t0
        tried += 1
        if resp.status_code >= 500 and not _neighbour_down(resp):
            failures.append(f"{label} {case.formatted_path} → {resp.status_code}: {resp.text[:200]}")
        if took > SLOW_REQUEST_S:
            slow.append(f"{label} {case.formatted_path}: {took:.1f} s")

    run()
    return tried, failures, slow


def test_no_input_makes_a_service_fail(service: tuple[str, TestClient]) -> None:
    name, client = service
    schema = openapi.from_dict(client.app.openapi())  # type: ignore[attr-defined]
    auth = {"Authorization": f"Bearer {TOKEN}"}
    tried = 0
    failures: list[str] = []
    slow: list[str] = []
    for result in schema.get_all_operations():
        assert isinstance(result, Ok), result
        op = result.ok()
        if (op.method.upper(), op.path) in SKIP:
            continue
        n, bad, late = _fuzz(client, op, auth)
        tried, failures, slow = tried + n, failures + bad, slow + late
    figure(f"schemathesis {name} (no 5xx)", tried, len(failures))
    assert not failures, "\n".join(failures[:20])
    assert not slow, "\n".join(slow[:20])
