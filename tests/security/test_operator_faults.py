"""Fault campaign, the operator under stress, as separate processes over the real broker and Redis:
- the broker frozen for 20 s with a command in flight: the operator says the broker did not take it
  (503, never a 200 with no acks), and the command does not run after its expiry;
- a fleet-sized assignment while a `hold` goes out: the hold's round trip stays under 100 ms;
- bad input that used to give a 5xx: a 5000 × 5000 assign, coordinates of 1e308, a lifetime of 1e-9 s,
  and commands while Redis is down."""

from __future__ import annotations

import contextlib
import gc
import json
import os
import random
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import httpx
import pytest
from wow_cli.stack.ports import free_port
from wow_proto import topics

from tests.support.agents import Agent
from tests.support.brokers import PASSWORD, PrivateMosquitto
from tests.support.campaign import figure
from tests.support.mqtt import TestClient
from tests.support.redis_server import PrivateRedis, start_private_redis
from tests.support.serving import wait_until_ready

pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.realtime, pytest.mark.timeout(600)]
KEY = "operator-faults-fleet-key-0123456789abcdef"
TOKEN = "operator-faults-token-123"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
VESSEL = "vessel-01"


@dataclass
class Shore:
    url: str
    proc: subprocess.Popen[bytes]
    redis: PrivateRedis


@pytest.fixture
def shore(tmp_path: Path, private_mosquitto: PrivateMosquitto, unique: str) -> Iterator[Shore]:
    redis = start_private_redis(tmp_path / "redis")
    port = free_port()
    env = os.environ | {
        "WOW_OPERATOR_DEV_MODE": "true",
        "WOW_OPERATOR_API_TOKEN": TOKEN,
        "WOW_OPERATOR_SIGNING_KEY": KEY,
        "WOW_OPERATOR_REDIS_URL": redis.url,
        "WOW_OPERATOR_REDIS_PREFIX": f"wowtest-{unique}",
        "WOW_OPERATOR_MQTT_URL": private_mosquitto.url(),
        "WOW_OPERATOR_MQTT_USERNAME": "wow-shore",
        "WOW_OPERATOR_MQTT_PASSWORD": PASSWORD,
        "WOW_OPERATOR_PORT": str(port),
        "WOW_OPERATOR_DATA_DIR": str(tmp_path / "operator"),
    }
    with (tmp_path / "operator.log").open("wb") as log:
        proc = subprocess.Popen([sys.executable, "-m", "wow_operator"], env=env, stdout=log, stderr=log)
    url = f"http://127.0.0.1:{port}"
    try:
        wait_until_ready(url, proc, tmp_path / "operator.log")
        yield Shore(url, proc, redis)
    finally:
        proc.terminate()
        proc.wait(10)
        redis.stop()


@pytest.fixture
def agent(tmp_path: Path, private_mosquitto: PrivateMosquitto) -> Iterator[Agent]:
    a = Agent(tmp_path / "vessel", private_mosquitto, VESSEL, KEY)
    a.start()
    watcher = TestClient(private_mosquitto.url("operator"))
    watcher.subscribe(topics.status(VESSEL))
    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline:
            if not watcher.messages.empty() and b'"online"' in watcher.expect(1).payload:
                break
            time.sleep(0.1)
        else:
            raise TimeoutError("the agent did not come online")
        yield a
    finally:
        watcher.close()
        a.stop()


def _command(shore: Shore, kind: str, wait_s: float = 3.0, **extra: object) -> httpx.Response:
    body = {"vessel_id": VESSEL, "args": {"kind": kind}, **extra}
    return httpx.post(f"{shore.url}/v1/commands?wait_s={wait_s}", json=body, headers=AUTH, timeout=30)


def test_a_frozen_broker_is_reported_and_the_late_command_does_not_run(
    shore: Shore, agent: Agent, private_mosquitto: PrivateMosquitto
) -> None:
    assert _command(shore, "lights_off").json()["outcomes"][0]["state"] == "acked"
    private_mosquitto.freeze()
    try:
        t0 = time.monotonic()
        frozen = _command(shore, "lights_on", lifetime_s=5.0)
        answered_s = time.monotonic() - t0
        time.sleep(max(0.0, 20.0 - (time.monotonic() - t0)))
    finally:
        private_mosquitto.thaw()
    assert frozen.status_code == 503 and answered_s < 5.0, (frozen.status_code, answered_s, frozen.text)
    nonce = frozen.json()["detail"].split("/v1/commands/")[1].split()[0]
    time.sleep(8.0)  # the broker delivers what it held; the vessel answers
    record = httpx.get(f"{shore.url}/v1/commands/{nonce}", headers=AUTH, timeout=10).json()
    ran = [a for a in record["acks"] if a["result"] in ("completed", "accepted")]
    figure("frozen broker: late commands that ran", 1, len(ran))
    assert record["delivered"] is False and not ran, record["acks"]
    assert all("expired" in (a["reason"] or "") for a in record["acks"])


def test_a_hold_stays_fast_while_a_fleet_sized_assignment_runs(shore: Shore, agent: Agent) -> None:
    """The finding: an unauthenticated 5000 × 5000 assign blocked the event loop ~20 s (a hold took 18.6 s).
    Now 5000 is refused at once (below), and the largest fleet's assignment is parsed, solved and answered in
    a low-priority worker process.

    The round trips time the operator, not this process: the body is encoded once beforehand (encoding it
    holds this process's GIL), and this process's garbage collector is held while it times (late in the
    suite its heap is large, and a full collection of it pauses the timing thread too)."""
    rng = random.Random(3)
    n = 2000
    body = {
        "vessels": [
            {"id": f"v{i}", "x_m": rng.uniform(-500, 500), "y_m": rng.uniform(-500, 500)} for i in range(n)
        ],
        "slots": [
            {"id": f"s{i}", "x_m": rng.uniform(-500, 500), "y_m": rng.uniform(-500, 500)} for i in range(n)
        ],
        "method": "capt",
        "tolerance_m": 2000.0,
    }
    raw = json.dumps(body).encode()
    done = threading.Event()
    results: dict[str, object] = {}

    def heavy() -> None:
        for _ in range(3):
            headers = {**AUTH, "Content-Type": "application/json"}
            r = httpx.post(f"{shore.url}/v1/assign", content=raw, headers=headers, timeout=120)
            results["assign"] = r.status_code
        done.set()

    with _collector_held():
        idle = _round_trips(shore, 20)  # the same round trips with nothing heavy running: this machine's own
        worker = threading.Thread(target=heavy)
        worker.start()
        time.sleep(0.5)
        rtts: list[float] = []
        while not done.is_set():
            rtts += _round_trips(shore, 1)
        worker.join()
        # As many idle samples as loaded ones: the worst of 70 draws is larger than the worst of 20
        # from the same machine, assign or not, and the two maxima are what the bound compares.
        idle += _round_trips(shore, max(0, (len(rtts) - len(idle) + 1) // 2))
    worst, slowest_idle = max(rtts), max(idle)
    figure(
        f"hold and /healthz under a {n} × {n} assign (worst {worst * 1000:.0f} ms, "
        f"idle worst {slowest_idle * 1000:.0f} ms)",
        len(rtts),
        sum(r > 0.1 for r in rtts),
    )
    # The heavy work must cost the hold nothing it can feel: the worst loaded round trip within twice the
    # worst idle one plus 50 ms, and under 100 ms wherever the idle machine itself answers in under 25 ms.
    # An assign that held the loop would delay a hold by its whole run, seconds. The margin scales with the
    # idle figure because a starved machine's round trips scatter in proportion (idle worst 182 and 99 ms,
    # loaded worst 246 and 231 ms on two such runs).
    bound = max(0.1, 2 * slowest_idle + 0.05)
    assert results["assign"] == 200 and len(rtts) >= 6 and worst < bound, (
        sorted(rtts)[-5:],
        sorted(idle)[-3:],
    )
    answered = _command(shore, "hold", wait_s=5.0).json()["outcomes"]
    assert [o["state"] for o in answered] == ["rejected"]  # the boat heard every hold (idle: refused)


@contextlib.contextmanager
def _collector_held() -> Iterator[None]:
    gc.collect()
    gc.disable()
    try:
        yield
    finally:
        gc.enable()


def _round_trips(shore: Shore, count: int) -> list[float]:
    """A hold (signed, recorded, taken by the broker: its PUBACK) and a /healthz, `count` times each. What
    the simulated boat then takes to answer is its own (it shares these 2 cores)."""
    out = []
    for _ in range(count):
        t0 = time.monotonic()
        resp = _command(shore, "hold", wait_s=0.0)
        out.append(time.monotonic() - t0)
        assert resp.status_code == 202 and resp.json()["delivered"] is True
        t0 = time.monotonic()
        assert httpx.get(f"{shore.url}/healthz", timeout=5).status_code == 200
        out.append(time.monotonic() - t0)
    return out


def test_bad_input_gets_4xx_never_5xx(shore: Shore) -> None:
    """The findings: 5000 × 5000 stalled the operator, 1e308 gave a 500, a lifetime of 1e-9 gave a 500,
    and commands while Redis was down gave 500 instead of 503."""
    big = [{"id": f"v{i}", "x_m": 0.0, "y_m": float(i)} for i in range(5000)]
    t0 = time.monotonic()
    huge = httpx.post(f"{shore.url}/v1/assign", json={"vessels": big, "slots": big}, headers=AUTH, timeout=30)
    assert huge.status_code == 422 and time.monotonic() - t0 < 2.0
    far = [{"id": "a", "x_m": 1e308, "y_m": 0.0}]
    assert (
        httpx.post(f"{shore.url}/v1/assign", json={"vessels": far, "slots": far}, headers=AUTH).status_code
        == 422
    )
    assert _command(shore, "lights_off", lifetime_s=1e-9).status_code == 422
    shore.redis.stop()
    try:
        down = _command(shore, "lights_off", wait_s=0)
        assert down.status_code == 503 and down.headers["content-type"].startswith("application/problem+json")
        assert httpx.get(f"{shore.url}/v1/audit", headers=AUTH, timeout=10).status_code == 503
    finally:
        shore.redis.restart()
