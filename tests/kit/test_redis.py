"""The kit's Redis client against the real Redis."""

from __future__ import annotations

import pytest
from wow_kit.redis import create_redis, redis_ok

pytestmark = pytest.mark.integration


async def test_round_trip_and_readiness(redis_url: str, unique: str) -> None:
    client = create_redis(redis_url)
    key = f"wow-test:{unique}"
    await client.set(key, b"\x00binary\xff", ex=30)
    assert await client.get(key) == b"\x00binary\xff"
    await client.delete(key)
    assert await redis_ok(client) == (True, None)
    await client.aclose()


async def test_unreachable_redis_is_not_ready() -> None:
    client = create_redis("redis://127.0.0.1:1/0")
    ok, detail = await redis_ok(client, timeout_s=1.0)
    assert not ok
    assert detail
    await client.aclose()
