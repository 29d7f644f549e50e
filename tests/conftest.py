"""Shared fixtures: the real Redis (6379) and Mosquitto (1883), and private brokers on free ports."""

from __future__ import annotations

import contextlib
import os
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.support.brokers import PrivateMosquitto, start_private_mosquitto

REALTIME_GROUP = "realtime"
"""The pytest-xdist group every `realtime` test shares: one worker runs them, one after another."""
BESIDE_REALTIME_NICE = 10
"""Under pytest-xdist, every other test runs this much nicer than the `realtime` ones [nice steps]: the
suite's CPU work fills the time a realtime test spends waiting, and takes little of what it needs."""
HEAVY_POLICY_ENV = "WOW_HEAVY_SCHED"
"""wow_kit.heavy.POLICY_ENV, which the services read at start (named here: the suite imports no service)."""
REDIS_URL = os.environ.get("WOW_TEST_REDIS_URL", "redis://127.0.0.1:6379/0")
MQTT_URL = os.environ.get("WOW_TEST_MQTT_URL", "mqtt://127.0.0.1:1883")
REPO = Path(__file__).resolve().parents[1]


@pytest.hookimpl(tryfirst=True)  # before pytest-xdist reads the groups (`--dist loadgroup`)
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Under pytest-xdist each module's tests stay in one worker, in order: a module fixture (a live stack,
    a private broker) starts once, and the Studio's steps build on each other. The `realtime` tests hold
    wall-clock bounds (a show flown, a round trip's latency) and each starts a stack of its own, so they
    also share one worker and never overlap one another; the rest of the suite runs beside them."""
    for item in items:
        if item.get_closest_marker("xdist_group"):
            continue
        group = REALTIME_GROUP if item.get_closest_marker("realtime") else item.nodeid.split("::", 1)[0]
        item.add_marker(pytest.mark.xdist_group(group))


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item: pytest.Item) -> None:
    """Each test (and what it starts) at its priority: normal for a realtime test, nicer for the rest, when
    tests run on workers side by side. Raising the priority again needs the privilege (root, as in CI);
    without it a worker stays nice, and the two run on equal terms."""
    if "PYTEST_XDIST_WORKER" not in os.environ:
        return
    realtime = item.get_closest_marker("realtime") is not None
    # A realtime test's stack does its heavy work (SITL validation, assignment) below normal priority; at
    # SCHED_IDLE it would wait on the nice tests beside it, which is the inversion the nicing exists to avoid.
    if realtime:
        os.environ[HEAVY_POLICY_ENV] = "nice"
    else:
        os.environ.pop(HEAVY_POLICY_ENV, None)
    nice = 0 if realtime else BESIDE_REALTIME_NICE
    with contextlib.suppress(OSError):
        os.setpriority(os.PRIO_PROCESS, 0, nice)


@pytest.fixture
def redis_url() -> str:
    return REDIS_URL


@pytest.fixture
def mqtt_url() -> str:
    return MQTT_URL


@pytest.fixture
def unique() -> str:
    """A short unique token, so tests sharing the real Redis and broker never see each other's data."""
    return uuid.uuid4().hex[:10]


@pytest.fixture
def private_mosquitto(tmp_path: Path) -> Iterator[PrivateMosquitto]:
    """A Mosquitto of our own, started with the deploy/ ACL and a password file made for the test."""
    broker = start_private_mosquitto(tmp_path / "mosquitto")
    try:
        yield broker
    finally:
        broker.stop()
