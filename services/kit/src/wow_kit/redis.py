"""The async Redis client every service uses (redis-py)."""

from __future__ import annotations

import asyncio

from redis.asyncio import Redis


def create_redis(url: str) -> Redis:
    """A pooled client. Connecting is lazy: nothing touches the network until the first command."""
    return Redis.from_url(url, decode_responses=False, socket_connect_timeout=2.0, health_check_interval=15)


async def redis_ok(client: Redis, timeout_s: float = 1.0) -> tuple[bool, str | None]:
    try:
        await asyncio.wait_for(client.ping(), timeout_s)
    except Exception as exc:  # any failure means "not ready"; the reason goes to /readyz
        return False, f"{type(exc).__name__}: {exc}"
    return True, None
