"""The audio service's state: files on disk, metadata in Redis, features in memory, analysis in the back."""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import AsyncIterator
from pathlib import Path

import numpy as np
import numpy.typing as npt
from wow_kit.context import ServiceContext
from wow_kit.problems import ProblemError
from wow_proto.audio import AudioInfo, AudioStatus

from wow_audio import results
from wow_audio.analysis.pipeline import Features
from wow_audio.analyzer import Analyzer
from wow_audio.intake import Checked
from wow_audio.kernels import warm_up
from wow_audio.repository import AudioRepository
from wow_audio.settings import AudioSettings
from wow_audio.upload import Received

F32 = npt.NDArray[np.float32]


class AudioService:
    def __init__(self, ctx: ServiceContext, settings: AudioSettings) -> None:
        self.ctx, self.settings = ctx, settings
        root = Path(settings.data_dir)
        self.audio_dir, self.tmp_dir = root / "audio", root / "tmp"
        self.paths = results.Paths(root)
        self.repo = AudioRepository(ctx.require_redis(), settings)
        self.cache = results.FeatureCache(self.paths)
        self.analyzer = Analyzer(ctx, self.repo, self.paths, settings.rhythm_backend)

    def file_of(self, info: AudioInfo) -> Path:
        return self.audio_dir / f"{info.audio_id}{Path(info.filename).suffix.lower() or '.audio'}"

    async def register(self, received: Received, checked: Checked) -> tuple[AudioInfo, bool]:
        """Store a checked upload under its hash; an identical earlier upload is returned as it is."""
        existing = await self.repo.get(received.sha256)
        if existing is not None and existing.status != AudioStatus.FAILED and self.file_of(existing).exists():
            received.path.unlink(missing_ok=True)
            return existing, False
        name = Path(received.filename).stem[:200] + checked.extension
        info = AudioInfo(
            audio_id=received.sha256,
            filename=name,
            format=checked.format,
            sample_rate_hz=checked.sample_rate_hz,
            channels=checked.channels,
            duration_s=checked.duration_s,
            size_bytes=received.size_bytes,
            status=AudioStatus.PENDING,
        )
        target = self.file_of(info)
        target.parent.mkdir(parents=True, exist_ok=True)
        received.path.replace(target)  # atomic: the file appears whole or not at all
        await self.repo.put(info)
        self.analyzer.submit(info, target)
        return info, True

    async def info(self, audio_id: str) -> AudioInfo:
        info = await self.repo.get(audio_id)
        if info is None:
            raise ProblemError(404, "Not Found", f"no audio {audio_id}", slug="no-such-audio")
        return info

    async def ready_info(self, audio_id: str) -> AudioInfo:
        info = await self.info(audio_id)
        if info.status == AudioStatus.FAILED:
            raise ProblemError(
                409, "Analysis failed", info.error or "analysis failed", slug="analysis-failed"
            )
        if info.status != AudioStatus.READY:
            raise ProblemError(
                409,
                "Not analysed yet",
                f"analysis is {info.status.value} ({info.progress:.0%})",
                slug="analysis-pending",
                headers={"Retry-After": "1"},
            )
        return info

    async def features(self, audio_id: str) -> Features:
        await self.ready_info(audio_id)
        return await asyncio.to_thread(self.cache.get, audio_id)

    async def band_envelope(self, info: AudioInfo, band: str, lo_hz: float, hi_hz: float) -> F32:
        key = band if band != "custom" else f"custom:{lo_hz:g}:{hi_hz:g}"
        cached = await self.repo.band(info.audio_id, key)
        if cached is not None:
            return cached
        env = await asyncio.to_thread(
            results.custom_band, self.paths, info.audio_id, info.sample_rate_hz, lo_hz, hi_hz
        )
        await self.repo.put_band(info.audio_id, key, env)
        return env

    async def resume_unfinished(self) -> None:
        """Analyses cut short by a restart start again from the stored file."""
        for info in await self.repo.unfinished():
            path = self.file_of(info)
            if path.exists():
                self.analyzer.submit(info, path)


def lifespan_hook(settings: AudioSettings):  # type: ignore[no-untyped-def]
    @contextlib.asynccontextmanager
    async def hook(ctx: ServiceContext) -> AsyncIterator[None]:
        svc = AudioService(ctx, settings)
        ctx.extras["audio"] = svc
        if settings.warm_up:
            # In the background, holding the analysis slot: readiness never waits for a cold numba compile,
            # and the first real analysis starts once the kernels are ready.
            svc.analyzer.run_exclusive(warm_up)
        await svc.resume_unfinished()
        yield
        await svc.analyzer.drain()

    return hook
