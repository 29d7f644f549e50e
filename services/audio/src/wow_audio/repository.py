"""Audio metadata and per-band envelopes in Redis."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from redis.asyncio import Redis
from wow_proto.audio import AudioInfo, AudioStatus

from wow_audio.settings import AudioSettings

F32 = npt.NDArray[np.float32]


class AudioRepository:
    def __init__(self, redis: Redis, settings: AudioSettings) -> None:
        self.redis = redis
        self.settings = settings

    def _meta(self, audio_id: str) -> str:
        return self.settings.redis_key("meta", audio_id)

    def _band(self, audio_id: str, band: str) -> str:
        return self.settings.redis_key("band", audio_id, band)

    async def get(self, audio_id: str) -> AudioInfo | None:
        raw = await self.redis.get(self._meta(audio_id))
        return None if raw is None else AudioInfo.model_validate_json(raw)

    async def put(self, info: AudioInfo) -> None:
        await self.redis.set(self._meta(info.audio_id), info.model_dump_json())

    async def update(self, audio_id: str, **changes: object) -> AudioInfo | None:
        info = await self.get(audio_id)
        if info is None:
            return None
        new = info.model_copy(update=changes)
        await self.put(new)
        return new

    async def unfinished(self) -> list[AudioInfo]:
        out = []
        async for key in self.redis.scan_iter(match=self.settings.redis_key("meta", "*"), count=500):
            raw = await self.redis.get(key)
            if raw is None:
                continue
            info = AudioInfo.model_validate_json(raw)
            if info.status in (AudioStatus.PENDING, AudioStatus.ANALYZING):
                out.append(info)
        return out

    async def band(self, audio_id: str, band: str) -> F32 | None:
        raw = await self.redis.get(self._band(audio_id, band))
        if raw is None:
            return None
        # The client never decodes responses, so values are bytes.
        return np.frombuffer(raw if isinstance(raw, bytes) else raw.encode(), dtype="<f4")

    async def put_band(self, audio_id: str, band: str, envelope: F32) -> None:
        await self.redis.set(self._band(audio_id, band), np.asarray(envelope, dtype="<f4").tobytes())
