"""An LTE link emulator: an asyncio TCP proxy between a vessel and the broker (netem is not available here).

Each direction delays every chunk by a latency drawn from [latency_min_s, latency_max_s] plus Gaussian
jitter, never reordering (it is TCP). A lost segment costs a retransmission timeout rather than bytes,
because TCP under the MQTT session retransmits. Scheduled blackout windows cut every open connection and
refuse new ones until the window ends, which is what a dead cell looks like to the MQTT client: its
keep-alive fails, the broker fires the last will, and the client reconnects with backoff afterwards.
Blackouts are scheduled on an injected clock, so a faster-than-real-time SITL can schedule them in its own
time.
"""

from __future__ import annotations

import asyncio
import contextlib
import random
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class LteProfile:
    latency_min_s: float = 0.08
    """One-way latency, lower bound [s]."""
    latency_max_s: float = 0.25
    """One-way latency, upper bound [s]."""
    jitter_s: float = 0.02
    """Standard deviation added to each chunk's latency [s]."""
    loss: float = 0.01
    """Probability that a chunk needs a retransmission [1]."""
    retransmit_s: float = 0.2
    """What a retransmission costs [s]."""
    blackouts: tuple[tuple[float, float], ...] = ()
    """Windows [start, end) on the emulator's clock in which the link is dead [s]."""


class LteEmulator:
    def __init__(
        self,
        upstream: tuple[str, int],
        profile: LteProfile | None = None,
        *,
        clock: Callable[[], float] = time.monotonic,
        seed: int = 0,
    ) -> None:
        self.upstream, self.profile, self.clock = upstream, profile or LteProfile(), clock
        self.rng = random.Random(seed)
        self.port = 0
        self.cuts = 0
        self.refused = 0
        self.bytes_forwarded = 0
        self._server: asyncio.Server | None = None
        self._writers: set[asyncio.StreamWriter] = set()
        self._watch: asyncio.Task[None] | None = None
        self._ordered: tuple[tuple[float, float], ...] = ()
        """Windows ordered at run time (cut_for), on top of the profile's scheduled ones."""

    def dead_at(self, t_s: float) -> bool:
        return any(start <= t_s < end for start, end in (*self.profile.blackouts, *self._ordered))

    def cut_for(self, duration_s: float) -> None:
        """Kill the link from now for duration_s (a new window; safe to call from any thread)."""
        if duration_s > 0:
            now = self.clock()
            self._ordered = (*self._ordered, (now, now + duration_s))

    async def start(self, host: str = "127.0.0.1", port: int = 0) -> int:
        self._server = await asyncio.start_server(self._accept, host, port)
        self.port = int(self._server.sockets[0].getsockname()[1])
        self._watch = asyncio.create_task(self._watch_blackouts())
        return self.port

    async def stop(self) -> None:
        if self._watch:
            self._watch.cancel()
        if self._server:
            self._server.close()
        self._cut_all()

    def _latency(self) -> float:
        p = self.profile
        delay = self.rng.uniform(p.latency_min_s, p.latency_max_s) + self.rng.gauss(0.0, p.jitter_s)
        if self.rng.random() < p.loss:
            delay += p.retransmit_s
        return max(0.0, delay)

    async def _accept(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        if self.dead_at(self.clock()):
            self.refused += 1
            writer.close()
            return
        try:
            up_reader, up_writer = await asyncio.open_connection(*self.upstream)
        except OSError:
            writer.close()
            return
        self._writers |= {writer, up_writer}
        await asyncio.gather(self._pipe(reader, up_writer), self._pipe(up_reader, writer))
        self._writers -= {writer, up_writer}

    async def _pipe(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        """Forward one direction, each chunk delivered at its own (monotone) due time."""
        queue: asyncio.Queue[tuple[float, bytes]] = asyncio.Queue()
        loop = asyncio.get_running_loop()

        async def deliver() -> None:
            while True:
                due, chunk = await queue.get()
                if not chunk:
                    break
                await asyncio.sleep(max(0.0, due - loop.time()))
                writer.write(chunk)
                self.bytes_forwarded += len(chunk)
                await writer.drain()

        sender = asyncio.create_task(deliver())
        last_due = 0.0
        try:
            while chunk := await reader.read(65536):
                last_due = max(last_due, loop.time() + self._latency())
                queue.put_nowait((last_due, chunk))
        except (ConnectionError, OSError):
            pass
        queue.put_nowait((0.0, b""))
        with contextlib.suppress(ConnectionError, OSError, asyncio.CancelledError):
            await sender
        writer.close()

    async def _watch_blackouts(self) -> None:
        while True:
            if self.dead_at(self.clock()) and self._writers:
                self.cuts += 1
                self._cut_all()
            await asyncio.sleep(0.02)

    def _cut_all(self) -> None:
        for w in list(self._writers):
            w.transport.abort()
        self._writers.clear()


class LteThread:
    """Runs an emulator on its own event loop thread, for synchronous callers (tests, `wow sim`)."""

    def __init__(self, emulator: LteEmulator) -> None:
        self.emulator = emulator
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._loop.run_forever, daemon=True, name="lte")

    def __enter__(self) -> LteEmulator:
        self._thread.start()
        asyncio.run_coroutine_threadsafe(self.emulator.start(), self._loop).result(5)
        return self.emulator

    def __exit__(self, *exc: object) -> None:
        asyncio.run_coroutine_threadsafe(self.emulator.stop(), self._loop).result(5)
        asyncio.run_coroutine_threadsafe(self._drain(), self._loop).result(5)
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(5)
        self._loop.close()

    async def _drain(self) -> None:
        """Cancel what is still running (pipes of cut connections), so the loop closes cleanly."""
        me = asyncio.current_task()
        tasks = [t for t in asyncio.all_tasks() if t is not me]
        for t in tasks:
            t.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
