"""Shared fixtures: the real Redis (6379) and Mosquitto (1883), and private brokers on free ports."""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.support.brokers import PrivateMosquitto, start_private_mosquitto

REDIS_URL = os.environ.get("WOW_TEST_REDIS_URL", "redis://127.0.0.1:6379/0")
MQTT_URL = os.environ.get("WOW_TEST_MQTT_URL", "mqtt://127.0.0.1:1883")
REPO = Path(__file__).resolve().parents[1]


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
