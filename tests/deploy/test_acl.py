"""The deploy/ ACL, enforced by a real Mosquitto: each vessel is confined to its own topics."""

from __future__ import annotations

import pytest
from wow_proto import topics

from tests.support.brokers import PrivateMosquitto
from tests.support.mqtt import TestClient

pytestmark = pytest.mark.integration


def _granted(codes: list[object]) -> bool:
    return all(not getattr(c, "is_failure", False) for c in codes)


def test_vessel_cannot_read_another_vessels_commands(private_mosquitto: PrivateMosquitto) -> None:
    v1 = TestClient(private_mosquitto.url("vessel-01"))
    # Mosquitto 2.0 may grant the SUBACK but must never deliver: the read ACL is checked per message.
    v1.subscribe(topics.cmd("vessel-02"))
    v1.subscribe("wow/v1/vessels/+/cmd")
    operator = TestClient(private_mosquitto.url("operator"))
    operator.publish(topics.cmd("vessel-02"), b"{}")
    assert v1.nothing_within(0.5)
    operator.publish(topics.cmd("vessel-01"), b"mine")
    assert v1.expect().payload == b"mine"
    v1.close()
    operator.close()


def test_vessel_cannot_publish_another_vessels_telemetry(private_mosquitto: PrivateMosquitto) -> None:
    shore = TestClient(private_mosquitto.url("wow-shore"))
    assert _granted(shore.subscribe(topics.all_vessels(topics.TopicKind.TELEMETRY)))
    v1 = TestClient(private_mosquitto.url("vessel-01"))
    v1.publish(topics.telemetry("vessel-02"), b"forged")
    assert shore.nothing_within(0.5)
    v1.publish(topics.telemetry("vessel-01"), b"own")
    msg = shore.expect()
    assert (msg.topic, msg.payload) == (topics.telemetry("vessel-01"), b"own")
    v1.close()
    shore.close()


def test_vessel_reads_its_own_cmd_fleet_cmd_and_rtk(private_mosquitto: PrivateMosquitto) -> None:
    v1 = TestClient(private_mosquitto.url("vessel-01"))
    for t in (topics.cmd("vessel-01"), topics.fleet_cmd(), topics.rtk()):
        assert _granted(v1.subscribe(t))
    operator = TestClient(private_mosquitto.url("operator"))
    for t in (topics.cmd("vessel-01"), topics.fleet_cmd(), topics.rtk()):
        operator.publish(t, b"x")
        assert v1.expect().topic == t
    v1.close()
    operator.close()


def test_anonymous_and_wrong_password_are_refused(private_mosquitto: PrivateMosquitto) -> None:
    shore, fleet = private_mosquitto.port, private_mosquitto.fleet_port
    for url in (
        f"mqtt://127.0.0.1:{shore}",
        f"mqtt://127.0.0.1:{fleet}",
        f"mqtt://vessel-01:wrong@127.0.0.1:{fleet}",
        private_mosquitto.url("vessel-01", listener="shore"),  # a vessel's credential is unknown on shore
        private_mosquitto.url("wow-shore", listener="fleet"),  # and a shore one on the fleet listener
    ):
        client = TestClient(url)
        assert client.connect_reason.is_failure, url
        client.close()
