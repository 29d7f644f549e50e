"""Projects and shows in Redis (metadata, with AOF for durability) and on the volume (show files).

A project is a hash (current revision, name, times) plus one key per revision holding that revision's
document, so history is never rewritten. Saving is compare-and-set on the revision under WATCH: two writers
holding the same revision cannot both win, and the loser learns the current revision (HTTP 412). Shows are
immutable and content-addressed: the file goes to disk first (atomically), then its metadata to Redis, so a
show listed is always a show that can be read.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from redis.asyncio import Redis
from redis.asyncio.client import Pipeline
from redis.exceptions import WatchError
from wow_proto.project import Project
from wow_proto.store import ProjectSummary, RevisionInfo, SimValidation, StoredShow


class ConflictError(Exception):
    """The caller's revision is not the current one."""

    def __init__(self, current: int) -> None:
        super().__init__(f"the project is at revision {current}")
        self.current = current


class NotFoundError(KeyError):
    """No such project, revision or show."""


class Repository:
    def __init__(
        self, redis: Redis, prefix: Callable[..., str], files: Path, now: Callable[[], float]
    ) -> None:
        self.redis, self.key, self.files, self._now = redis, prefix, files, now
        (files / "shows").mkdir(parents=True, exist_ok=True)
        (files / "audio").mkdir(parents=True, exist_ok=True)

    def utc_now(self) -> datetime:
        return datetime.fromtimestamp(self._now(), UTC)

    # ---- projects ----------------------------------------------------------------------------------
    async def create(self, project: Project) -> int:
        meta = self.key("project", project.id)
        async with self.redis.pipeline(transaction=True) as pipe:
            try:
                await pipe.watch(meta)
                if await pipe.exists(meta):
                    raise ConflictError(int(await pipe.hget(meta, "revision") or 0))
                pipe.multi()  # type: ignore[no-untyped-call]
                self._write(pipe, project, 1)
                await pipe.execute()
            except WatchError as exc:
                raise ConflictError(0) from exc
        return 1

    async def update(self, project: Project, expected: int) -> int:
        meta = self.key("project", project.id)
        async with self.redis.pipeline(transaction=True) as pipe:
            try:
                await pipe.watch(meta)
                current = await pipe.hget(meta, "revision")
                if current is None:
                    raise NotFoundError(project.id)
                if int(current) != expected:
                    raise ConflictError(int(current))
                pipe.multi()  # type: ignore[no-untyped-call]
                self._write(pipe, project, expected + 1)
                await pipe.execute()
            except WatchError as exc:  # someone saved between our read and our write
                raise ConflictError(int(await self.redis.hget(meta, "revision") or 0)) from exc
        return expected + 1

    def _write(self, p: Pipeline, project: Project, revision: int) -> None:
        now = self.utc_now().isoformat()
        p.set(self.key("project", project.id, "rev", str(revision)), project.to_json_bytes())
        p.hset(
            self.key("project", project.id),
            mapping={
                "revision": revision,
                "name": project.name,
                "updated_at": now,
                "audio_id": project.audio.audio_id if project.audio else "",
            },
        )
        p.zadd(self.key("project", project.id, "revs"), {f"{revision}|{now}|{project.name}": revision})
        p.sadd(self.key("projects"), project.id)

    async def get(self, project_id: str, revision: int | None = None) -> tuple[Project, int]:
        current = await self.redis.hget(self.key("project", project_id), "revision")
        if current is None:
            raise NotFoundError(project_id)
        rev = int(current) if revision is None else revision
        raw = await self.redis.get(self.key("project", project_id, "rev", str(rev)))
        if raw is None:
            raise NotFoundError(f"{project_id} revision {rev}")
        return Project.model_validate_json(raw), rev

    async def delete(self, project_id: str, expected: int) -> None:
        meta = self.key("project", project_id)
        async with self.redis.pipeline(transaction=True) as pipe:
            try:
                await pipe.watch(meta)
                current = await pipe.hget(meta, "revision")
                if current is None:
                    raise NotFoundError(project_id)
                if int(current) != expected:
                    raise ConflictError(int(current))
                revs = [self.key("project", project_id, "rev", str(r)) for r in range(1, int(current) + 1)]
                pipe.multi()  # type: ignore[no-untyped-call]
                pipe.delete(meta, self.key("project", project_id, "revs"), *revs)
                pipe.srem(self.key("projects"), project_id)
                await pipe.execute()
            except WatchError as exc:
                raise ConflictError(int(await self.redis.hget(meta, "revision") or 0)) from exc

    async def summaries(self) -> list[ProjectSummary]:
        ids = sorted(_s(i) for i in await self.redis.smembers(self.key("projects")))
        out = []
        for pid in ids:
            meta = {_s(k): _s(v) for k, v in (await self.redis.hgetall(self.key("project", pid))).items()}
            if meta:
                out.append(
                    ProjectSummary(
                        id=pid,
                        name=meta["name"],
                        revision=int(meta["revision"]),
                        updated_at=datetime.fromisoformat(meta["updated_at"]),
                        audio_id=meta.get("audio_id") or None,
                    )
                )
        return out

    async def revisions(self, project_id: str) -> list[RevisionInfo]:
        entries: Any = await self.redis.zrange(self.key("project", project_id, "revs"), 0, -1)
        if not entries:
            raise NotFoundError(project_id)
        out = []
        for e in entries:
            rev, when, name = _s(e).split("|", 2)
            out.append(RevisionInfo(revision=int(rev), saved_at=datetime.fromisoformat(when), name=name))
        return out

    # ---- shows -------------------------------------------------------------------------------------
    async def put_show(self, meta: StoredShow, raw: bytes) -> StoredShow:
        path = self.show_path(meta.content_hash)
        if not path.exists():
            tmp = path.with_suffix(f".{uuid.uuid4().hex[:8]}.part")
            tmp.write_bytes(raw)
            tmp.replace(path)  # the file is complete before anything says it exists
        key = self.key("show", meta.content_hash)
        existing = await self.redis.get(key)
        if existing is not None:  # immutable: the first record stands
            return StoredShow.model_validate_json(existing)
        await self.redis.set(key, meta.to_json_bytes())
        await self.redis.zadd(
            self.key("project", meta.project_id, "shows"), {meta.content_hash: meta.project_revision}
        )
        return meta

    async def show(self, content_hash: str) -> StoredShow:
        raw, sim = await self.redis.mget(
            self.key("show", content_hash), self.key("show", content_hash, "sim")
        )
        if raw is None or not self.show_path(content_hash).exists():
            raise NotFoundError(content_hash)
        meta = StoredShow.model_validate_json(raw)
        if sim is not None:
            meta = meta.model_copy(update={"sim": SimValidation.model_validate_json(sim)})
        return meta

    async def set_sim(self, content_hash: str, sim: SimValidation) -> StoredShow:
        """Attach the latest SITL validation. The show record itself stays immutable; this sits beside it."""
        await self.show(content_hash)
        await self.redis.set(self.key("show", content_hash, "sim"), sim.to_json_bytes())
        return await self.show(content_hash)

    async def shows_of(self, project_id: str) -> list[StoredShow]:
        hashes: Any = await self.redis.zrange(self.key("project", project_id, "shows"), 0, -1)
        return [await self.show(_s(h)) for h in hashes]

    # ---- audio archive (the master audio a project references, by sha256) ---------------------------
    def audio_path(self, audio_id: str) -> Path:
        return self.files / "audio" / audio_id

    def put_audio(self, audio_id: str, raw: bytes) -> None:
        path = self.audio_path(audio_id)
        if not path.exists():
            tmp = path.with_suffix(f".{uuid.uuid4().hex[:8]}.part")
            tmp.write_bytes(raw)
            tmp.replace(path)

    def audio(self, audio_id: str) -> bytes | None:
        path = self.audio_path(audio_id)
        return path.read_bytes() if path.exists() else None

    def show_path(self, content_hash: str) -> Path:
        return self.files / "shows" / f"{content_hash}.wowshow"


def _s(value: bytes | str) -> str:
    return value.decode() if isinstance(value, bytes) else value
