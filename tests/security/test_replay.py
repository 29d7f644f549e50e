"""Fault campaign: captured commands replayed at a real SITL agent, verbatim and altered, before and after
the agent is killed (-9) and started again. 0 accepted; a fresh command still runs."""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from wow_proto import topics
from wow_proto.commands import Ack, AckResult, Command, CommandKind, LightsOffArgs, LightsOnArgs
from wow_proto.telemetry import VesselStatus
from wow_proto.timebase import GpsSeconds, gps_from_unix
from wow_vessel.sim.commander import Commander

from tests.support.agents import Agent
from tests.support.brokers import PrivateMosquitto
from tests.support.campaign import figure, next_message
from tests.support.mqtt import TestClient

pytestmark = [pytest.mark.integration, pytest.mark.slow]
KEY = "replay-campaign-fleet-key-0123456789abcdef"
VESSEL = "vessel-01"


@pytest.fixture
def agent(tmp_path: Path, private_mosquitto: PrivateMosquitto) -> Iterator[Agent]:
    a = Agent(tmp_path / "vessel", private_mosquitto, VESSEL, KEY)
    try:
        yield a
    finally:
        if a.proc is not None and a.proc.poll() is None:
            a.kill()


def _now() -> GpsSeconds:
    return GpsSeconds(float(gps_from_unix(time.time())))


def _wait_online(op: TestClient, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        msg = next_message(op, 1.0)
        if msg is None:
            continue
        if (
            msg.topic == topics.status(VESSEL)
            and VesselStatus.model_validate_json(msg.payload).availability == "online"
        ):
            return
    raise TimeoutError("the agent did not come online")


def _send(op: TestClient, raw: bytes, nonce: str, timeout_s: float = 10.0) -> Ack | None:
    """Publish raw command bytes and return the ack for nonce (None: no ack, e.g. unparseable)."""
    op.publish(topics.cmd(VESSEL), raw)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        msg = next_message(op, 0.5)
        if msg is None:
            continue
        if msg.topic == topics.ack(VESSEL):
            ack = Ack.model_validate_json(msg.payload)
            if ack.nonce == nonce:
                return ack
    return None


def _variants(cmd: Command) -> list[tuple[str, Command]]:
    """The capture, and forgeries an attacker without the key can make of it."""
    return [
        ("verbatim", cmd),
        ("seq+1", cmd.model_copy(update={"seq": cmd.seq + 1})),
        ("new nonce", cmd.model_copy(update={"nonce": "f" * 32})),
        ("later expiry", cmd.model_copy(update={"expires_at_gps_s": cmd.expires_at_gps_s + 600})),
        ("issuer", cmd.model_copy(update={"issuer": "mallory"})),
        ("kind", cmd.model_copy(update={"kind": CommandKind.LIGHTS_ON, "args": LightsOnArgs()})),
    ]


def test_captured_commands_never_run_again(agent: Agent, private_mosquitto: PrivateMosquitto) -> None:
    op = TestClient(private_mosquitto.url("operator"))
    op.subscribe(topics.status(VESSEL))
    op.subscribe(topics.ack(VESSEL))
    cmdr = Commander(KEY.encode(), issuer="operator", lifetime_s=120.0)
    agent.start()
    tried = accepted = 0
    try:
        _wait_online(op)
        captured = cmdr.make(LightsOffArgs(), _now(), VESSEL)
        first = _send(op, captured.to_json_bytes(), captured.nonce)
        assert first is not None and first.result is AckResult.COMPLETED
        for phase in ("before restart", "after restart"):
            if phase == "after restart":
                agent.kill()
                agent.start()
                _wait_online(op)
            for name, forged in _variants(captured):
                ack = _send(op, forged.to_json_bytes(), forged.nonce, timeout_s=5.0)
                tried += 1
                if ack is not None and ack.result in (AckResult.COMPLETED, AckResult.ACCEPTED):
                    accepted += 1
                    print(f"ACCEPTED {phase} {name}: {ack}")
        figure("replay (verbatim and altered, before and after kill -9)", tried, accepted)
        assert accepted == 0
        window = json.loads((agent.config.parent / "replay.json").read_text())
        assert window["last_seq"] == captured.seq and captured.nonce in window["nonces"]
        fresh = cmdr.make(LightsOnArgs(), _now(), VESSEL)
        ack = _send(op, fresh.to_json_bytes(), fresh.nonce)
        assert ack is not None and ack.result is AckResult.COMPLETED  # the agent obeys what is new
    finally:
        op.close()
