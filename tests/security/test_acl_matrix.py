"""Fault campaign: the broker's ACL across a 50-vessel fleet, and client-id takeover. 0 leaks.

Every vessel tries to read every other vessel's commands and to publish every other vessel's telemetry,
status and acks; one vessel's credential tries to take over another's session by its client id, and each
credential tries the other listener.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from wow_proto import topics
from wow_proto.ids import vessel_ids

from tests.support.brokers import PrivateMosquitto, start_private_mosquitto
from tests.support.campaign import figure
from tests.support.mqtt import Msg, TestClient

pytestmark = [pytest.mark.integration, pytest.mark.slow]
FLEET = vessel_ids(50)


@pytest.fixture(scope="module")
def broker(tmp_path_factory: pytest.TempPathFactory) -> Iterator[PrivateMosquitto]:
    b = start_private_mosquitto(tmp_path_factory.mktemp("acl") / "mosquitto", tuple(FLEET))
    try:
        yield b
    finally:
        b.stop()


def _drain(client: TestClient, settle_s: float = 1.0) -> list[Msg]:
    time.sleep(settle_s)
    out = []
    while not client.messages.empty():
        out.append(client.messages.get_nowait())
    return out


def test_no_vessel_reads_another_vessels_commands(broker: PrivateMosquitto) -> None:
    vessels = {v: TestClient(broker.url(v)) for v in FLEET}
    operator = TestClient(broker.url("operator"))
    try:
        for client in vessels.values():
            client.subscribe("wow/v1/vessels/+/cmd")  # may be granted; delivery is checked per message
        for v in FLEET:
            operator.publish(topics.cmd(v), v.encode())
        leaks, tried = 0, 0
        for v, client in vessels.items():
            got = _drain(client, 0.05)
            tried += len(FLEET) - 1
            leaks += sum(1 for m in got if m.topic != topics.cmd(v))
            assert [m.payload for m in got if m.topic == topics.cmd(v)] == [v.encode()], v
        figure("ACL read (cmd of others)", tried, leaks)
        assert leaks == 0
    finally:
        for client in [*vessels.values(), operator]:
            client.close()


def test_no_vessel_publishes_as_another(broker: PrivateMosquitto) -> None:
    shore = TestClient(broker.url("wow-shore"))
    shore.subscribe("wow/v1/vessels/#")
    vessels = {v: TestClient(broker.url(v)) for v in FLEET}
    try:
        tried = 0
        for v, client in vessels.items():
            for other in FLEET:
                if other == v:
                    continue
                for topic in (topics.telemetry(other), topics.status(other), topics.ack(other)):
                    client.client.publish(topic, f"forged-by:{v}".encode(), qos=0)
                    tried += 1
        got = _drain(shore, 2.0)
        leaks = sum(1 for m in got if m.payload.startswith(b"forged-by:"))
        figure("ACL write (telemetry/status/ack of others)", tried, leaks)
        assert leaks == 0
    finally:
        for client in [*vessels.values(), shore]:
            client.close()


def test_a_vessel_cannot_take_over_another_vessels_session(broker: PrivateMosquitto) -> None:
    """The finding: any vessel credential could connect as `vessel-04`, kick it off the broker and, with
    clean_start=False, resume its persistent session."""
    victim = TestClient(broker.url("vessel-04"), client_id="vessel-04", clean_start=False)
    victim.subscribe(topics.cmd("vessel-04"))
    operator = TestClient(broker.url("operator"))
    tried = leaks = 0
    try:
        for thief_id in ("vessel-05", "vessel-17", "vessel-50"):
            thief = TestClient(broker.url(thief_id), client_id="vessel-04", clean_start=False)
            thief.subscribe("wow/v1/vessels/+/cmd")
            operator.publish(topics.cmd("vessel-04"), b"for-04")
            tried += 1
            stolen = any(m.payload == b"for-04" for m in _drain(thief, 0.5))
            kicked = victim.disconnected.is_set()
            leaks += int(stolen or kicked)
            assert [m.payload for m in _drain(victim, 0.1)] == [b"for-04"]
            thief.close()
        figure("client-id takeover", tried, leaks)
        assert leaks == 0
    finally:
        victim.close()
        operator.close()


def test_credentials_work_only_on_their_own_listener(broker: PrivateMosquitto) -> None:
    tried = leaks = 0
    for user, wrong in [(v, "shore") for v in FLEET[:10]] + [("wow-shore", "fleet"), ("operator", "fleet")]:
        client = TestClient(broker.url(user, listener=wrong))
        tried += 1
        leaks += int(not client.connect_reason.is_failure)
        client.close()
    figure("cross-listener login", tried, leaks)
    assert leaks == 0


def test_the_broker_files_are_private(broker: PrivateMosquitto) -> None:
    for name in ("passwd-shore", "passwd-fleet", "mosquitto.conf"):
        assert (Path(broker.workdir) / name).stat().st_mode & 0o077 == 0, name
