"""The telemetry service against the real Mosquitto and Redis: ingest, history, alerts, bad payloads."""

from __future__ import annotations

import re
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from wow_proto.events import Event
from wow_proto.examples import telemetry
from wow_proto.timebase import gps_from_unix
from wow_telemetry.app import create_app
from wow_telemetry.settings import TelemetrySettings

from tests.support.auth import ROLE_TOKENS, VIEWER
from tests.support.mqtt import TestClient as MqttClient

pytestmark = pytest.mark.integration


@pytest.fixture
def client(tmp_path: Path, redis_url: str, mqtt_url: str, unique: str) -> Iterator[TestClient]:
    settings = TelemetrySettings(
        dev_mode=True,
        api_token="test-token-123",
        **ROLE_TOKENS,  # type: ignore[arg-type]
        redis_url=redis_url,
        mqtt_url=mqtt_url,
        data_dir=tmp_path / "data",
        redis_prefix=f"wowtest-{unique}",
    )
    with TestClient(create_app(settings), headers=VIEWER) as c:
        deadline = time.monotonic() + 10
        while c.get("/readyz").json().get("ready") is not True and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.3)  # the routes subscribe on connect
        yield c


def _malformed(client: TestClient) -> float:
    lines = client.get("/metrics").text.splitlines()
    counted = [line for line in lines if line.startswith("wow_mqtt_malformed_total{")]
    return sum(float(line.rsplit(" ", 1)[1]) for line in counted)


def _wait(predicate, timeout_s: float = 5.0) -> None:  # type: ignore[no-untyped-def]
    deadline = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


def test_ingest_history_alerts_and_bad_payloads(client: TestClient, mqtt_url: str, unique: str) -> None:
    vid = f"t-{unique}"
    vessel = MqttClient(mqtt_url)
    listener = MqttClient(mqtt_url)
    listener.subscribe("wow/v1/events/telemetry/alert")
    topic = f"wow/v1/vessels/{vid}/telemetry"
    try:
        base = telemetry().model_copy(update={"vessel_id": vid, "show_time_s": None})
        for k in range(20):
            now = float(gps_from_unix(time.time()))
            vessel.publish(
                topic, base.model_copy(update={"seq": k, "gps_time_s": now}).to_json_bytes(), qos=0
            )
        _wait(lambda: len(client.get(f"/v1/fleet/{vid}/history?limit=50").json()) == 20)
        history = client.get(f"/v1/fleet/{vid}/history?limit=5").json()
        assert [h["seq"] for h in history] == [19, 18, 17, 16, 15]
        _wait(lambda: client.get(f"/v1/fleet/{vid}").json()["telemetry"]["seq"] == 19)
        view = client.get(f"/v1/fleet/{vid}").json()
        assert view["telemetry"]["seq"] == 19 and view["flags"] == []
        assert any(v["vessel_id"] == vid for v in client.get("/v1/fleet").json()["vessels"])
        low = base.model_copy(
            update={"seq": 20, "battery": base.battery.model_copy(update={"state_of_charge": 0.05})}
        )
        vessel.publish(topic, low.to_json_bytes(), qos=0)
        ev = Event.model_validate_json(listener.expect(5).payload)
        assert ev.data.vessel_id == vid and ev.data.flag.value == "low-battery" and ev.data.active  # type: ignore[union-attr]
        vessel.publish(topic, b"{not json", qos=0)
        vessel.publish(f"wow/v1/vessels/{vid}-x/telemetry", low.to_json_bytes(), qos=0)  # id mismatch
        _wait(lambda: "malformed" in client.get("/metrics").text)
        _wait(lambda: "low-battery" in client.get(f"/v1/fleet/{vid}").json()["flags"])  # after a flush
        assert client.get("/v1/fleet/nobody-here").status_code == 404

        # JSON has no NaN, but a hostile client can write one, and pydantic would read it: a NaN position
        # compares false with every deviation limit. It is counted and dropped like any malformed sample.
        before = _malformed(client)
        hostile = re.sub(
            rb'"x_m":[^,}]+', b'"x_m":NaN', low.model_copy(update={"seq": 21}).to_json_bytes(), count=1
        )
        assert b'"x_m":NaN' in hostile
        vessel.publish(topic, hostile, qos=0)
        _wait(lambda: _malformed(client) > before)
        time.sleep(0.3)  # past a flush: the view must still hold the last good sample
        assert client.get(f"/v1/fleet/{vid}").json()["telemetry"]["seq"] == 20
    finally:
        vessel.close()
        listener.close()
