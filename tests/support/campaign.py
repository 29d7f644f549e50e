"""What every fault-campaign test prints: its figure, tried / held / failed."""

from __future__ import annotations

import queue

from tests.support.mqtt import Msg, TestClient


def figure(name: str, tried: int, failed: int) -> str:
    line = f"{name}: tried {tried}, held {tried - failed}, failed {failed}"
    print(f"\n{line}")
    return line


def next_message(client: TestClient, timeout_s: float) -> Msg | None:
    try:
        return client.expect(timeout_s)
    except queue.Empty:
        return None
