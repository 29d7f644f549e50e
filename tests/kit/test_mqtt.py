"""The kit's MQTT client against real brokers: routing, malformed payloads, bounds, reconnect, last will."""

from __future__ import annotations

import asyncio
import contextlib
import subprocess
import sys
import time
from collections.abc import Awaitable, Callable
from pathlib import Path

import pytest
from pydantic import BaseModel
from wow_kit.metrics import Metrics
from wow_kit.mqtt import MqttClient, MqttPublishError, Received
from wow_proto import examples, topics
from wow_proto.telemetry import Telemetry, VesselStatus
from wow_proto.topics import TOPIC_SPECS, TopicKind

from tests.support.brokers import PASSWORD, PrivateMosquitto
from tests.support.mqtt import TestClient

pytestmark = pytest.mark.integration


async def _eventually(cond: object, timeout_s: float = 5.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not cond():  # type: ignore[operator]
        if time.monotonic() > deadline:
            raise AssertionError("condition not met in time")
        await asyncio.sleep(0.02)


def _metric(m: Metrics, name: str, labels: dict[str, str] | None = None) -> float:
    value = m.registry.get_sample_value(name, labels or {})
    return float(value or 0.0)


async def _client(url: str, name: str, **kw: object) -> MqttClient:
    client = MqttClient(url, client_id=f"{name}-{time.monotonic_ns()}", metrics=Metrics(name), **kw)  # type: ignore[arg-type]
    await client.start()
    await client.wait_connected()
    return client


async def test_typed_route_delivers_models(mqtt_url: str, unique: str) -> None:
    vid = f"v{unique}"
    got: list[Telemetry] = []

    async def on_telemetry(_topic: str, msg: Telemetry) -> None:
        got.append(msg)

    client = await _client(mqtt_url, "typed")
    client.route(topics.telemetry(vid), Telemetry, on_telemetry)
    await asyncio.sleep(0.2)
    sample = examples.telemetry().model_copy(update={"vessel_id": vid})
    client.publish(topics.telemetry(vid), sample)
    await _eventually(lambda: got)
    assert got[0] == sample
    await client.stop()


async def test_publish_refuses_the_wrong_model(mqtt_url: str) -> None:
    client = await _client(mqtt_url, "wrong")
    with pytest.raises(MqttPublishError):
        client.publish(topics.status("vessel-01"), examples.telemetry())
    await client.stop()


def _topic_for(kind: TopicKind, unique: str) -> str:
    vid = f"v{unique}"
    return {
        TopicKind.TELEMETRY: topics.telemetry(vid),
        TopicKind.STATUS: topics.status(vid),
        TopicKind.CMD: topics.cmd(vid),
        TopicKind.ACK: topics.ack(vid),
        TopicKind.FLEET_CMD: topics.fleet_cmd(),
        TopicKind.RTK: topics.rtk(),
        TopicKind.EVENT: topics.event("test", f"k{unique}"),
    }[kind]


async def test_malformed_payloads_on_every_topic_are_counted_and_dropped(mqtt_url: str, unique: str) -> None:
    delivered: list[BaseModel] = []

    async def handler(_topic: str, msg: BaseModel) -> None:
        delivered.append(msg)

    client = await _client(mqtt_url, "malformed")
    for kind, spec in TOPIC_SPECS.items():
        client.route(_topic_for(kind, unique), spec.payload, handler, name=kind.value)
    await asyncio.sleep(0.3)
    garbage = [b"", b"\xff\xfe", b"{not json", b"[]", b'{"vessel_id": "AB/CD"}', b"null", b"1" * 5000]
    for kind in TOPIC_SPECS:
        for payload in garbage:
            client.publish_raw(_topic_for(kind, unique), payload, qos=1)
    await _eventually(lambda: client.stats.malformed == len(garbage) * len(TOPIC_SPECS), 10)
    assert delivered == []
    for kind in TOPIC_SPECS:
        assert _metric(client.metrics, "wow_mqtt_malformed_total", {"route": kind.value}) == len(garbage)
    # The client is still alive and still delivers good messages.
    good = examples.telemetry().model_copy(update={"vessel_id": f"v{unique}"})
    client.publish(topics.telemetry(f"v{unique}"), good)
    await _eventually(lambda: delivered)
    assert delivered == [good]
    await client.stop()


async def test_handler_exceptions_are_counted_not_fatal(mqtt_url: str) -> None:
    client = MqttClient(mqtt_url, client_id="boom", metrics=Metrics("boom"))
    calls: list[int] = []

    async def explode(_topic: str, _msg: Telemetry) -> None:
        calls.append(1)
        raise RuntimeError("handler bug")

    client.route(topics.all_vessels(TopicKind.TELEMETRY), Telemetry, explode, name="explode")
    item = Received("wow/v1/vessels/vessel-01/telemetry", examples.telemetry().to_json_bytes(), 0, False, 0.0)
    await client.dispatch(item)
    await client.dispatch(item)
    assert calls == [1, 1]
    assert _metric(client.metrics, "wow_mqtt_handler_errors_total", {"route": "explode"}) == 2


async def test_full_queue_drops_and_counts(mqtt_url: str, unique: str) -> None:
    gate = asyncio.Event()

    async def slow(_topic: str, _msg: Telemetry) -> None:
        await gate.wait()

    client = await _client(mqtt_url, "bounded", queue_size=5)
    vid = f"v{unique}"
    client.route(topics.telemetry(vid), Telemetry, slow)
    await asyncio.sleep(0.2)
    sample = examples.telemetry().model_copy(update={"vessel_id": vid})
    for _ in range(60):
        client.publish(topics.telemetry(vid), sample)
    await _eventually(lambda: client.stats.dropped >= 50, 10)
    assert _metric(client.metrics, "wow_mqtt_dropped_total") == client.stats.dropped
    gate.set()
    await client.stop()


async def test_reconnects_and_resubscribes_after_a_broker_restart(
    private_mosquitto: PrivateMosquitto,
) -> None:
    got: list[VesselStatus] = []

    async def on_status(_topic: str, msg: VesselStatus) -> None:
        got.append(msg)

    client = await _client(private_mosquitto.url("wow-shore"), "reconnect")
    client.route(topics.all_vessels(TopicKind.STATUS), VesselStatus, on_status)
    await asyncio.sleep(0.2)
    await asyncio.to_thread(private_mosquitto.restart)
    await _eventually(lambda: not client.connected, 5)
    await client.wait_connected(timeout_s=20)
    await asyncio.sleep(0.3)
    client.publish(topics.status("vessel-01"), examples.vessel_status())
    await _eventually(lambda: got, 5)
    assert client.stats.connects >= 2
    await client.stop()


_WILL_SCRIPT = """
import os, sys, time
import asyncio
from wow_kit.metrics import Metrics
from wow_kit.mqtt import MqttClient, Will
from wow_proto import topics
from wow_proto.telemetry import VesselStatus

async def main():
    vid = sys.argv[2]
    will = Will(topics.status(vid), VesselStatus.offline(vid))
    c = MqttClient(sys.argv[1], client_id=vid, metrics=Metrics("will"), will=will)
    await c.start()
    await c.wait_connected()
    print("connected", flush=True)
    time.sleep(30)

asyncio.run(main())
"""


def test_last_will_marks_a_vanished_client_offline(
    private_mosquitto: PrivateMosquitto, tmp_path: Path
) -> None:
    url = private_mosquitto.url("vessel-01")
    proc = subprocess.Popen([sys.executable, "-c", _WILL_SCRIPT, url, "vessel-01"], stdout=subprocess.PIPE)
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == b"connected"
    watcher = TestClient(private_mosquitto.url("wow-shore"))
    watcher.subscribe(topics.status("vessel-01"))
    proc.kill()
    proc.wait()
    proc.stdout.close()
    msg = watcher.expect(timeout_s=10)
    status = VesselStatus.model_validate_json(msg.payload)
    assert status.availability == "offline"
    watcher.close()
    late = TestClient(private_mosquitto.url("operator"))
    late.subscribe(topics.status("vessel-01"))
    retained = late.expect(timeout_s=5)
    assert retained.retain
    late.close()
    assert PASSWORD


async def _stuck_in_handler(
    mqtt_url: str, unique: str, handler: Callable[[str, Telemetry], Awaitable[None]], entered: asyncio.Event
) -> MqttClient:
    vid = f"v{unique}"
    client = await _client(mqtt_url, "stubborn")
    client.route(topics.telemetry(vid), Telemetry, handler)
    await asyncio.sleep(0.2)
    client.publish(topics.telemetry(vid), examples.telemetry().model_copy(update={"vessel_id": vid}))
    await asyncio.wait_for(entered.wait(), 5)
    return client


async def test_stop_ends_a_dispatcher_whose_handler_swallowed_the_cancel(mqtt_url: str, unique: str) -> None:
    entered = asyncio.Event()

    async def absorbs_one_cancel(_topic: str, _msg: Telemetry) -> None:
        entered.set()
        # As a client library caught mid-request may: the cancel is absorbed and the handler returns.
        with contextlib.suppress(asyncio.CancelledError):
            await asyncio.sleep(3600)

    client = await _stuck_in_handler(mqtt_url, unique, absorbs_one_cancel, entered)
    t0 = time.monotonic()
    await asyncio.wait_for(client.stop(step_s=2.0), 10)
    assert time.monotonic() - t0 < 2.0
    assert client._dispatcher is not None and client._dispatcher.done()


async def test_stop_is_bounded_by_a_handler_that_never_ends(
    mqtt_url: str, unique: str, caplog: pytest.LogCaptureFixture
) -> None:
    entered, release = asyncio.Event(), asyncio.Event()

    async def refuses_every_cancel(_topic: str, _msg: Telemetry) -> None:
        entered.set()
        while not release.is_set():
            with contextlib.suppress(asyncio.CancelledError):
                await asyncio.sleep(0.05)

    client = await _stuck_in_handler(mqtt_url, unique, refuses_every_cancel, entered)
    t0 = time.monotonic()
    await asyncio.wait_for(client.stop(step_s=1.0), 10)
    assert 0.9 < time.monotonic() - t0 < 3.0
    assert "mqtt dispatcher did not end" in caplog.text
    release.set()  # let the left-behind task finish before the loop closes
    assert client._dispatcher is not None
    await asyncio.wait({client._dispatcher}, timeout=2)
