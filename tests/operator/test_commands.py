"""The operator over REST and the real Mosquitto to a real SITL agent: signed commands, acks, the audit."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from wow_operator.app import create_app
from wow_operator.assign import assign
from wow_operator.settings import OperatorSettings
from wow_proto.operator import Assignment, AssignRequest, LiveState
from wow_proto.telemetry import VesselFault
from wow_proto.timebase import gps_from_unix
from wow_vessel.link import LinkConfig, VesselLink

from tests.support.auth import NO_AUTH, ROLE_TOKENS, VIEWER
from tests.support.shows import line_show
from tests.support.solo import KEY, Solo

pytestmark = pytest.mark.integration
TOKEN = {"Authorization": "Bearer test-token-123"}


@pytest.fixture
def operator(tmp_path: Path, redis_url: str, mqtt_url: str, unique: str) -> Iterator[TestClient]:
    settings = OperatorSettings(
        dev_mode=True,
        api_token="test-token-123",
        **ROLE_TOKENS,  # type: ignore[arg-type]
        redis_url=redis_url,
        mqtt_url=mqtt_url,
        data_dir=tmp_path,
        redis_prefix=f"wowtest-{unique}",
        signing_key=KEY.decode(),
    )
    with TestClient(create_app(settings), headers=VIEWER) as c:
        yield c


def test_darken_a_vessel_with_one_click_and_audit_it(
    operator: TestClient, mqtt_url: str, unique: str
) -> None:
    # A client id of its own: the shared broker may still hold an earlier run's session for vessel-01.
    link = VesselLink(LinkConfig(mqtt_url, "vessel-01", client_id=f"vessel-01-{unique}"))
    solo = Solo(line_show(duration_s=10.0), link=link, gps_epoch_s=float(gps_from_unix(time.time())))
    solo.runtime.sensors.set_speed(1.0)  # type: ignore[attr-defined]
    link.start()
    assert link.wait_connected(10)
    stop = threading.Event()
    thread = threading.Thread(target=solo.runtime.run, args=(stop,), daemon=True)
    thread.start()
    try:
        resp = operator.post(
            "/v1/commands?wait_s=5",
            json={"vessel_id": "vessel-01", "args": {"kind": "lights_off"}},
            headers=TOKEN,
        )
        assert resp.status_code == 202, resp.text
        record = resp.json()
        assert record["command"]["signature"] and record["command"]["seq"] >= 1
        assert [a["result"] for a in record["acks"]] == ["completed"], record["acks"]
        assert VesselFault.DARKENED in solo.agent.faults
        again = operator.post(
            "/v1/commands", json={"vessel_id": "vessel-01", "args": {"kind": "lights_on"}}, headers=TOKEN
        ).json()
        assert again["command"]["seq"] > record["command"]["seq"]
        entries = operator.get("/v1/audit?limit=10").json()["entries"]
        events = [(e["event"], e["kind"], e["result"]) for e in entries]
        assert ("issued", "lights_off", None) in events and ("ack", "lights_off", "completed") in events
        nonce = record["command"]["nonce"]
        assert operator.get(f"/v1/commands/{nonce}").json()["acks"][0]["vessel_id"] == "vessel-01"
        # The Live panel's log keeps each command's outcome, per vessel, for a reloaded Studio.
        live = LiveState.model_validate_json(operator.get("/v1/live").content)
        assert [s.step for s in live.log[:2]] == ["command", "command"]
        assert "lights_off → vessel-01: 1 of 1 acked" in live.log[1].summary and live.log[1].ok
        assert live.content_hash is None and [n.action for n in live.next_steps] == ["upload"]
    finally:
        stop.set()
        thread.join(10)
        link.stop()


def test_commands_need_the_token_and_a_valid_body(operator: TestClient) -> None:
    body = {"vessel_id": "vessel-01", "args": {"kind": "lights_off"}}
    assert operator.post("/v1/commands", json=body, headers=NO_AUTH).status_code == 401
    assert operator.post("/v1/commands", json=body).status_code == 403  # a viewer may not command
    assert operator.get("/v1/audit", headers=NO_AUTH).status_code == 401  # nonces, who issued what
    bad = operator.post("/v1/commands", json={"args": {"kind": "self_destruct"}}, headers=TOKEN)
    assert bad.status_code == 422
    assert operator.get("/v1/commands/" + "a" * 32).status_code == 404


def test_assign_answers_from_the_worker_process_as_a_parsed_route_would(operator: TestClient) -> None:
    """/v1/assign reads its own body (to parse it off the event loop): the answer, the 422 and the token check
    must be what FastAPI gives a route that parses its body."""
    vessels = [{"id": f"v{k}", "x_m": 3.0 * k + 0.5, "y_m": 0.0} for k in range(5)]
    slots = [{"id": f"s{k}", "x_m": 3.0 * k, "y_m": 0.0} for k in range(5)]
    body = {"vessels": vessels, "slots": slots, "method": "lsap", "tolerance_m": 2.0}
    resp = operator.post("/v1/assign", json=body, headers=TOKEN)
    want = assign(AssignRequest.model_validate(body))
    assert resp.status_code == 200 and resp.headers["content-type"] == "application/json"
    assert Assignment.model_validate_json(resp.content) == want and len(want.pairs) == 5
    bad = operator.post("/v1/assign", json={**body, "slots": [{"id": "s0", "x_m": "east"}]}, headers=TOKEN)
    assert bad.status_code == 422 and bad.headers["content-type"].startswith("application/problem+json")
    assert {e["pointer"] for e in bad.json()["errors"]} == {"/slots/0/x_m", "/slots/0/y_m"}
    assert bad.json()["errors"][0]["loc"] == ["body", "slots", 0, "x_m"]
    broken = operator.post("/v1/assign", content=b'{"vessels": [', headers=TOKEN)
    assert broken.status_code == 422 and broken.json()["errors"][0]["type"] == "json_invalid"
    assert operator.post("/v1/assign", json=body, headers=NO_AUTH).status_code == 401
