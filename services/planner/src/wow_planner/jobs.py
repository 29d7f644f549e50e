"""Compile jobs on a Redis Stream with a consumer group, shared by every planner worker.

A job is its document (a key of its own, so the stream entry stays small) plus a stream entry. Workers read
with XREADGROUP; a worker that dies leaves its entry pending, and any live worker takes it over with
XAUTOCLAIM once it has been idle for ``claim_idle_s``. A live worker keeps its entry fresh by re-claiming
it while it works, so a long compile is never stolen. Status lives in a hash per job and is only ever moved
forward (queued → running → done | failed); a job whose result is already recorded is acknowledged again
rather than recompiled, so a crash between finishing and acknowledging loses nothing and doubles nothing.
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass
from typing import Any

from redis.asyncio import Redis
from redis.exceptions import ResponseError
from wow_proto.events import JobState
from wow_proto.rest import JobStatus

GROUP = "planner"
DOC_TTL_S = 24 * 3600
MAX_ATTEMPTS = 3


@dataclass(frozen=True)
class Keys:
    stream: str
    job_prefix: str
    doc_prefix: str

    def job(self, job_id: str) -> str:
        return f"{self.job_prefix}{job_id}"

    def doc(self, job_id: str) -> str:
        return f"{self.doc_prefix}{job_id}"


@dataclass(frozen=True)
class Claimed:
    entry_id: str
    job_id: str


class JobQueue:
    def __init__(self, redis: Redis, keys: Keys, consumer: str, *, claim_idle_s: float = 15.0) -> None:
        self.redis, self.keys, self.consumer = redis, keys, consumer
        self.claim_idle_ms = int(claim_idle_s * 1000)

    async def ensure_group(self) -> None:
        try:
            await self.redis.xgroup_create(self.keys.stream, GROUP, id="0", mkstream=True)
        except ResponseError as exc:
            if "BUSYGROUP" not in str(exc):
                raise

    async def submit(self, doc: bytes, kind: str = "compile") -> JobStatus:
        job_id = str(uuid.uuid4())
        status = JobStatus(job_id=job_id, kind=kind, state=JobState.QUEUED, fraction=0.0)
        pipe = self.redis.pipeline(transaction=True)
        pipe.set(self.keys.doc(job_id), doc, ex=DOC_TTL_S)
        pipe.hset(self.keys.job(job_id), mapping={"status": status.model_dump_json(), "attempts": 0})
        pipe.expire(self.keys.job(job_id), DOC_TTL_S)
        pipe.xadd(self.keys.stream, {"job": job_id})
        await pipe.execute()
        return status

    async def status(self, job_id: str) -> JobStatus | None:
        raw = await self.redis.hget(self.keys.job(job_id), "status")
        return JobStatus.model_validate_json(raw) if raw else None

    async def result(self, job_id: str) -> bytes | None:
        out: Any = await self.redis.hget(self.keys.job(job_id), "result")
        return _b(out)

    async def document(self, job_id: str) -> bytes | None:
        out: Any = await self.redis.get(self.keys.doc(job_id))
        return _b(out)

    async def next(self, block_ms: int = 1000) -> Claimed | None:
        """A job to work on: one left behind by a dead worker first, else a new one."""
        reply: Any = await self.redis.xautoclaim(
            self.keys.stream, GROUP, self.consumer, min_idle_time=self.claim_idle_ms, start_id="0-0", count=1
        )
        stolen = reply[1]
        if stolen:
            entry_id, fields = stolen[0]
            return Claimed(_s(entry_id), _s(fields[b"job"]))
        got: Any = await self.redis.xreadgroup(
            GROUP, self.consumer, {self.keys.stream: ">"}, count=1, block=block_ms
        )
        if not got:
            return None
        entry_id, fields = got[0][1][0]
        return Claimed(_s(entry_id), _s(fields[b"job"]))

    async def keep_alive(self, claimed: Claimed) -> None:
        """Reset the entry's idle time so nobody takes over a job that is still being worked on."""
        await self.redis.xclaim(self.keys.stream, GROUP, self.consumer, 0, [claimed.entry_id], justid=True)

    async def begin(self, claimed: Claimed) -> int:
        """Mark running; returns the attempt number (1 for the first)."""
        attempts = int(await self.redis.hincrby(self.keys.job(claimed.job_id), "attempts", 1))
        await self.progress(claimed.job_id, JobState.RUNNING, 0.05, f"attempt {attempts} on {self.consumer}")
        return attempts

    async def progress(
        self, job_id: str, state: JobState, fraction: float, message: str | None = None
    ) -> JobStatus:
        current = await self.status(job_id)
        kind = current.kind if current else "compile"
        result_id = current.result_id if current else None
        status = JobStatus(
            job_id=job_id, kind=kind, state=state, fraction=fraction, message=message, result_id=result_id
        )
        await self.redis.hset(self.keys.job(job_id), "status", status.model_dump_json())
        return status

    async def finish(self, claimed: Claimed, result: bytes, result_id: str) -> JobStatus:
        current = await self.status(claimed.job_id)
        status = JobStatus(
            job_id=claimed.job_id,
            kind=current.kind if current else "compile",
            state=JobState.DONE,
            fraction=1.0,
            result_id=result_id,
        )
        pipe = self.redis.pipeline(transaction=True)
        pipe.hset(
            self.keys.job(claimed.job_id), mapping={"status": status.model_dump_json(), "result": result}
        )
        pipe.xack(self.keys.stream, GROUP, claimed.entry_id)
        await pipe.execute()
        return status

    async def fail(self, claimed: Claimed, message: str) -> JobStatus:
        status = await self.progress(claimed.job_id, JobState.FAILED, 1.0, message[:500])
        await self.redis.xack(self.keys.stream, GROUP, claimed.entry_id)
        return status

    async def ack(self, claimed: Claimed) -> None:
        await self.redis.xack(self.keys.stream, GROUP, claimed.entry_id)


def _s(value: bytes | str) -> str:
    return value.decode() if isinstance(value, bytes) else value


def _b(value: bytes | str | None) -> bytes | None:
    return value.encode() if isinstance(value, str) else value
