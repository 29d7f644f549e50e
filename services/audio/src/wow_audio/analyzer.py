"""Background analysis: one track at a time in a worker thread, progress and results on MQTT."""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from wow_kit.context import ServiceContext
from wow_proto.audio import AudioInfo, AudioStatus
from wow_proto.events import AudioAnalyzed, AudioProgress

from wow_audio import results
from wow_audio.analysis.pipeline import Features, analyze, mono_from_file
from wow_audio.repository import AudioRepository
from wow_audio.waveform import pyramid

log = logging.getLogger(__name__)
PROGRESS_EVERY_S = 0.5


class Analyzer:
    def __init__(
        self, ctx: ServiceContext, repo: AudioRepository, paths: results.Paths, backend: str = "wow"
    ) -> None:
        self.ctx, self.repo, self.paths, self.backend = ctx, repo, paths, backend
        self._lock = asyncio.Semaphore(1)
        self._tasks: set[asyncio.Future[object]] = set()
        self.completed = ctx.metrics.counter("wow_audio_analyses_total", "Analyses finished", ("result",))
        self.seconds = ctx.metrics.histogram(
            "wow_audio_analysis_seconds", "Analysis wall time", (0.5, 1, 2, 5, 10, 30, 60, 120)
        )

    def run_exclusive(self, fn: Callable[[], object]) -> None:
        """Run fn in a worker thread while holding the analysis slot."""

        async def job() -> None:
            async with self._lock:
                try:
                    await asyncio.to_thread(fn)
                except Exception:
                    log.warning("background job failed", exc_info=True)

        self._track(asyncio.create_task(job()))

    def _track(self, task: asyncio.Future[object]) -> None:
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)

    def submit(self, info: AudioInfo, path: Path) -> None:
        self._track(asyncio.create_task(self._run(info, path), name=f"analyze-{info.audio_id[:12]}"))

    async def drain(self) -> None:
        if self._tasks:
            await asyncio.gather(*self._tasks, return_exceptions=True)

    async def _run(self, info: AudioInfo, path: Path) -> None:
        async with self._lock:
            loop = asyncio.get_running_loop()
            await self.repo.update(info.audio_id, status=AudioStatus.ANALYZING, progress=0.0)
            last = [0.0]

            def progress(stage: str, fraction: float) -> None:
                now = time.monotonic()
                if now - last[0] >= PROGRESS_EVERY_S or fraction >= 1.0:
                    last[0] = now
                    loop.call_soon_threadsafe(self._progress, info.audio_id, stage, fraction)

            started = time.monotonic()
            try:
                feats = await asyncio.to_thread(self._analyze, info.audio_id, path, progress)
            except Exception as exc:
                log.exception("analysis failed", extra={"audio_id": info.audio_id})
                await self.repo.update(info.audio_id, status=AudioStatus.FAILED, error=str(exc)[:500])
                self.completed.labels("failed").inc()
                self._publish(AudioAnalyzed(audio_id=info.audio_id, ok=False, error=str(exc)[:500]))
                return
            await self._cache_bands(info.audio_id, feats)
            tempo = float(feats.tempo_bpm)
            await self.repo.update(info.audio_id, status=AudioStatus.READY, progress=1.0, tempo_bpm=tempo)
            self.completed.labels("ready").inc()
            self.seconds.observe(time.monotonic() - started)
            self._publish(
                AudioAnalyzed(audio_id=info.audio_id, ok=True, duration_s=info.duration_s, tempo_bpm=tempo)
            )

    def _analyze(self, audio_id: str, path: Path, progress: object) -> Features:
        mono, sr = mono_from_file(path)
        writer = results.SpectrogramWriter(self.paths.spectrogram(audio_id), len(mono))
        try:
            feats = analyze(mono, sr, progress=progress, spec_sink=writer, backend=self.backend)  # type: ignore[arg-type]
        finally:
            writer.close()
        results.save(self.paths, audio_id, feats, pyramid(mono))
        return feats

    async def _cache_bands(self, audio_id: str, feats: Features) -> None:
        for name, env in feats.bands.items():
            await self.repo.put_band(audio_id, name, np.asarray(env, dtype=np.float32))

    def _progress(self, audio_id: str, stage: str, fraction: float) -> None:
        self._publish(AudioProgress(audio_id=audio_id, stage=stage, fraction=min(1.0, fraction)))
        self._track(asyncio.ensure_future(self.repo.update(audio_id, progress=min(1.0, fraction))))

    def _publish(self, data: AudioProgress | AudioAnalyzed) -> None:
        try:
            self.ctx.publish_event(data)
        except Exception:  # events are best-effort; the REST status is the record
            log.warning("could not publish audio event", exc_info=True)
