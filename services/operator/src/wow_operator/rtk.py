"""The RTK relay: RTCM3 corrections from an NTRIP caster or a TCP/serial-over-TCP base station to the fleet.

Bytes are cut into RTCM3 frames as they arrive: the extractor resynchronises on the preamble, and a frame
whose CRC fails is dropped (counted), never forwarded. Frames are batched into one ``RtkCorrection`` per
flush period and published on ``wow/v1/rtk/rtcm`` with QoS 0, never retained (the topic spec says so). A
byte budget caps the rate: corrections beyond it are dropped, because a stale correction is worse than none.
"""

from __future__ import annotations

import asyncio
import base64
from collections.abc import AsyncIterator, Callable
from dataclasses import dataclass, field
from urllib.parse import unquote, urlsplit

from wow_proto.rtk import RTCM3_PREAMBLE, RtkCorrection, crc24q
from wow_proto.timebase import gps_from_unix

MAX_BATCH_BYTES = 16_000
"""Below the proto's 16 KiB bound for one correction message [bytes]."""


@dataclass
class Rtcm3Stream:
    """Incremental RTCM3 framing over a byte stream."""

    buffer: bytearray = field(default_factory=bytearray)
    frames: int = 0
    crc_errors: int = 0
    skipped_bytes: int = 0

    def feed(self, data: bytes) -> list[bytes]:
        self.buffer += data
        return self._frames(at_end=False)

    def drain(self) -> list[bytes]:
        """The source ended: a preamble still waiting for its length's worth of bytes was noise, so step
        past it and recover the frames behind it."""
        return self._frames(at_end=True)

    def _frames(self, *, at_end: bool) -> list[bytes]:
        out: list[bytes] = []
        while True:
            start = self.buffer.find(RTCM3_PREAMBLE)
            if start < 0:
                self.skipped_bytes += len(self.buffer)
                self.buffer.clear()
                return out
            if start:
                self.skipped_bytes += start
                del self.buffer[:start]
            if len(self.buffer) >= 2 and self.buffer[1] & 0xFC:  # the six reserved bits are zero in RTCM3
                self.skipped_bytes += 1
                del self.buffer[:1]
                continue
            length = ((self.buffer[1] & 0x03) << 8) | self.buffer[2] if len(self.buffer) >= 3 else 0
            end = 3 + length + 3
            if len(self.buffer) < max(end, 6):
                if not at_end:
                    return out
                self.skipped_bytes += 1
                del self.buffer[:1]
                continue
            frame = bytes(self.buffer[:end])
            if crc24q(frame[:-3]) == int.from_bytes(frame[-3:], "big"):
                out.append(frame)
                self.frames += 1
                del self.buffer[:end]
            else:  # a false preamble or a damaged frame: step past this byte and look again
                self.crc_errors += 1
                del self.buffer[:1]


@dataclass
class RtkRelay:
    source: str
    publish: Callable[[RtkCorrection], None]
    max_bytes_per_s: float = 4000.0
    """Correction budget; typical RTCM3 streams need 500–2000 B/s [bytes/s]."""
    flush_s: float = 1.0
    stream: Rtcm3Stream = field(default_factory=Rtcm3Stream)
    seq: int = 0
    dropped_frames: int = 0
    _pending: list[bytes] = field(default_factory=list)
    _tokens: float = 0.0
    _last_s: float | None = None
    _last_flush_s: float = 0.0

    def feed(self, data: bytes, now_unix_s: float) -> None:
        self._take(self.stream.feed(data), now_unix_s)
        if (
            now_unix_s - self._last_flush_s >= self.flush_s
            or sum(map(len, self._pending)) > MAX_BATCH_BYTES // 2
        ):
            self.flush(now_unix_s)

    def _take(self, frames: list[bytes], now_unix_s: float) -> None:
        self._refill(now_unix_s)
        for frame in frames:
            if len(frame) > self._tokens:
                self.dropped_frames += 1
                continue
            self._tokens -= len(frame)
            self._pending.append(frame)

    def end(self, now_unix_s: float) -> None:
        """The source ended: what the stream still holds, then the last batch."""
        self._take(self.stream.drain(), now_unix_s)
        self.flush(now_unix_s)

    def _refill(self, now: float) -> None:
        if self._last_s is None:
            self._tokens = self.max_bytes_per_s * self.flush_s
        else:
            cap = self.max_bytes_per_s * self.flush_s
            self._tokens = min(cap, self._tokens + (now - self._last_s) * self.max_bytes_per_s)
        self._last_s = now

    def flush(self, now_unix_s: float) -> None:
        self._last_flush_s = now_unix_s
        batch = b""
        while self._pending and len(batch) + len(self._pending[0]) <= MAX_BATCH_BYTES:
            batch += self._pending.pop(0)
        self._pending.clear()
        if batch:
            self.publish(
                RtkCorrection(
                    seq=self.seq, gps_time_s=float(gps_from_unix(now_unix_s)), source=self.source, rtcm=batch
                )
            )
            self.seq += 1


async def tcp_source(host: str, port: int) -> AsyncIterator[bytes]:
    reader, writer = await asyncio.open_connection(host, port)
    try:
        while chunk := await reader.read(4096):
            yield chunk
    finally:
        writer.close()


async def ntrip_source(url: str) -> AsyncIterator[bytes]:
    """An NTRIP v1/v2 client: ntrip://user:password@caster:2101/MOUNTPOINT."""
    parts = urlsplit(url)
    if not parts.hostname or not parts.path.strip("/"):
        raise ValueError(f"NTRIP URL must look like ntrip://user:pw@host:2101/MOUNT, not {url!r}")
    reader, writer = await asyncio.open_connection(parts.hostname, parts.port or 2101)
    auth = ""
    if parts.username:
        token = base64.b64encode(
            f"{unquote(parts.username)}:{unquote(parts.password or '')}".encode()
        ).decode()
        auth = f"Authorization: Basic {token}\r\n"
    writer.write(
        (
            f"GET /{parts.path.strip('/')} HTTP/1.1\r\nHost: {parts.hostname}\r\nNtrip-Version: Ntrip/2.0\r\n"
            f"User-Agent: NTRIP WayOfWater/1.0\r\n{auth}Connection: close\r\n\r\n"
        ).encode()
    )
    await writer.drain()
    try:
        status = (await reader.readline()).decode(errors="replace").strip()
        if not (status.startswith("ICY 200") or (status.startswith("HTTP/") and " 200" in status)):
            raise ConnectionError(f"caster refused: {status or 'no answer'}")
        chunked = False
        if status.startswith("HTTP/"):
            while (line := (await reader.readline()).decode(errors="replace").strip()) != "":
                chunked |= line.lower().replace(" ", "") == "transfer-encoding:chunked"
        async for chunk in _dechunk(reader) if chunked else _raw(reader):
            yield chunk
    finally:
        writer.close()


async def _raw(reader: asyncio.StreamReader) -> AsyncIterator[bytes]:
    while chunk := await reader.read(4096):
        yield chunk


async def _dechunk(reader: asyncio.StreamReader) -> AsyncIterator[bytes]:
    """HTTP/1.1 chunked transfer coding, as NTRIP v2 casters send it."""
    while True:
        size_line = (await reader.readline()).split(b";")[0].strip()
        if not size_line:
            return
        size = int(size_line, 16)
        if size == 0:
            return
        yield await reader.readexactly(size)
        await reader.readexactly(2)


def open_source(url: str) -> AsyncIterator[bytes]:
    """ntrip://user:pw@caster:2101/MOUNT, or tcp://host:port for a base station (or serial-to-TCP bridge)."""
    parts = urlsplit(url)
    if parts.scheme == "ntrip":
        return ntrip_source(url)
    if parts.scheme == "tcp" and parts.hostname and parts.port:
        return tcp_source(parts.hostname, parts.port)
    raise ValueError(f"RTCM source must be ntrip://… or tcp://host:port, not {url!r}")


async def relay(
    url: str,
    publish: Callable[[RtkCorrection], None],
    clock: Callable[[], float],
    max_bytes_per_s: float = 4000.0,
) -> RtkRelay:
    """Relay one source until it ends; returns the relay with its counters."""
    name = urlsplit(url).path.strip("/") or urlsplit(url).netloc.split("@")[-1]
    r = RtkRelay(name, publish, max_bytes_per_s=max_bytes_per_s)
    async for chunk in open_source(url):
        r.feed(chunk, clock())
    r.end(clock())
    return r
