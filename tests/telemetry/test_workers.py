"""Two telemetry workers on one shared subscription: the fleet's messages split, one view, one alert each."""

from __future__ import annotations

import queue
import time
from collections.abc import Iterator
from contextlib import ExitStack
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from wow_proto.events import AlertFlag, Event
from wow_proto.examples import telemetry
from wow_proto.timebase import gps_from_unix
from wow_telemetry.app import create_app
from wow_telemetry.settings import TelemetrySettings

from tests.support.auth import ROLE_TOKENS, VIEWER
from tests.support.mqtt import TestClient as MqttClient

pytestmark = pytest.mark.integration


@pytest.fixture
def workers(tmp_path: Path, redis_url: str, mqtt_url: str, unique: str) -> Iterator[list[TestClient]]:
    with ExitStack() as stack:
        clients = []
        for k in range(2):
            settings = TelemetrySettings(
                dev_mode=True,
                api_token="test-token-123",
                **ROLE_TOKENS,  # type: ignore[arg-type]
                redis_url=redis_url,
                mqtt_url=mqtt_url,
                data_dir=tmp_path / f"w{k}",
                redis_prefix=f"wowtest-{unique}",
                port=18000 + k,
            )
            clients.append(stack.enter_context(TestClient(create_app(settings), headers=VIEWER)))
        time.sleep(0.8)  # both subscribe on connect
        yield clients


def test_split_messages_make_one_history_one_view_and_one_alert(
    workers: list[TestClient], mqtt_url: str, unique: str
) -> None:
    vid = f"w-{unique}"
    vessel, listener = MqttClient(mqtt_url), MqttClient(mqtt_url)
    listener.subscribe("wow/v1/events/telemetry/alert")
    topic = f"wow/v1/vessels/{vid}/telemetry"
    base = telemetry().model_copy(update={"vessel_id": vid, "show_time_s": None})
    try:
        low = base.battery.model_copy(update={"state_of_charge": 0.05})
        for k in range(200):
            sample = base.model_copy(
                update={"seq": k, "gps_time_s": float(gps_from_unix(time.time())), "battery": low}
            )
            vessel.publish(topic, sample.to_json_bytes(), qos=0)
        deadline = time.monotonic() + 10
        while len(workers[0].get(f"/v1/fleet/{vid}/history?limit=1000").json()) < 200:
            assert time.monotonic() < deadline, "history incomplete"
            time.sleep(0.05)
        seqs = {h["seq"] for h in workers[1].get(f"/v1/fleet/{vid}/history?limit=1000").json()}
        assert seqs == set(range(200))  # both workers wrote into the one ring buffer
        alerts = [Event.model_validate_json(listener.expect(5).payload)]
        end = time.monotonic() + 1.0
        while (left := end - time.monotonic()) > 0:
            try:
                alerts.append(Event.model_validate_json(listener.expect(left).payload))
            except queue.Empty:
                break
        low_alerts = [a for a in alerts if getattr(a.data, "flag", None) == AlertFlag.LOW_BATTERY]
        assert len(low_alerts) == 1  # raised on both workers, announced once
        for w in workers:  # one view, whichever worker answers
            assert "low-battery" in w.get(f"/v1/fleet/{vid}").json()["flags"]
        log = workers[1].get("/v1/alerts").json()["alerts"]
        assert [r["alert"]["flag"] for r in log if r["alert"]["vessel_id"] == vid] == ["low-battery"]
    finally:
        vessel.close()
        listener.close()
