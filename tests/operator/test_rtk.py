"""The RTK relay: framing with resync and CRC checks, the byte budget, NTRIP (v1 and chunked v2) and TCP."""

from __future__ import annotations

import asyncio
import os

import pytest
from hypothesis import given
from hypothesis import strategies as st
from wow_operator.rtk import Rtcm3Stream, RtkRelay, relay
from wow_proto.rtk import RtkCorrection, rtcm3_frame, split_rtcm3

T0 = 1_800_000_000.0
"""A Unix time in 2027 [s]."""


def _frames(n: int, size: int = 40) -> list[bytes]:
    return [rtcm3_frame(bytes([k % 256]) * size) for k in range(n)]


@given(st.lists(st.binary(min_size=1, max_size=200), min_size=1, max_size=12), st.integers(1, 64))
def test_every_good_frame_comes_out_whatever_the_noise_and_chunking(noise: list[bytes], chunk: int) -> None:
    good = _frames(len(noise))
    stream = b"".join(n.replace(b"\xd3", b"\xd2") + f for n, f in zip(noise, good, strict=True))
    s = Rtcm3Stream()
    out = []
    for i in range(0, len(stream), chunk):
        out += s.feed(stream[i : i + chunk])
    assert out == good


def test_a_false_preamble_waiting_for_bytes_at_the_end_of_the_stream_costs_no_frame() -> None:
    frames = _frames(3)
    noise = bytes([0xD3, 0x03, 0xFF])  # reserved bits clear, a 1023-byte length: it waits for more
    stream = Rtcm3Stream()
    got = stream.feed(noise + b"".join(frames))
    assert got == []  # mid-stream it may still be a frame
    assert stream.drain() == frames
    assert Rtcm3Stream().feed(bytes([0xD3, 0x40, 0x00]) + frames[0]) == frames[:1]  # reserved bits set: noise


def test_damaged_frames_are_dropped_not_forwarded() -> None:
    good = _frames(3)
    bad = bytearray(good[1])
    bad[10] ^= 0xFF
    s = Rtcm3Stream()
    assert s.feed(good[0] + bytes(bad) + good[2]) == [good[0], good[2]]
    assert s.crc_errors >= 1


def test_the_byte_budget_drops_what_it_cannot_afford() -> None:
    sent: list[RtkCorrection] = []
    r = RtkRelay("base", sent.append, max_bytes_per_s=100.0, flush_s=1.0)
    for k in range(10):  # 10 × 46-byte frames at once: only two fit the 100-byte budget
        r.feed(_frames(1)[0], T0 + k * 0.01)
    r.flush(T0 + 1.0)
    assert sum(len(split_rtcm3(c.rtcm)) for c in sent) == 2 and r.dropped_frames == 8
    r.feed(_frames(1)[0], T0 + 3.0)  # the budget refills with time
    r.flush(T0 + 3.0)
    assert len(split_rtcm3(sent[-1].rtcm)) == 1 and all(c.source == "base" for c in sent)


async def _caster(payload: bytes, *, chunked: bool, v1: bool) -> tuple[asyncio.Server, int]:
    async def handle(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        request = await reader.readuntil(b"\r\n\r\n")
        if b"GET /BASE1 " not in request or b"Authorization: Basic" not in request:
            writer.write(b"HTTP/1.1 401 Unauthorized\r\n\r\n")
        elif v1:
            writer.write(b"ICY 200 OK\r\n\r\n" + payload)
        elif chunked:
            writer.write(b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n")
            for i in range(0, len(payload), 37):
                part = payload[i : i + 37]
                writer.write(f"{len(part):x}\r\n".encode() + part + b"\r\n")
            writer.write(b"0\r\n\r\n")
        await writer.drain()
        writer.close()

    server = await asyncio.start_server(handle, "127.0.0.1", 0)
    return server, server.sockets[0].getsockname()[1]


@pytest.mark.parametrize(("v1", "chunked"), [(True, False), (False, True)])
def test_ntrip_v1_and_chunked_v2_casters(v1: bool, chunked: bool) -> None:
    frames = _frames(20)
    sent: list[RtkCorrection] = []

    async def go() -> None:
        server, port = await _caster(os.urandom(7) + b"".join(frames), chunked=chunked, v1=v1)
        async with server:
            await relay(f"ntrip://user:secret@127.0.0.1:{port}/BASE1", sent.append, lambda: T0)

    asyncio.run(go())
    assert [f for c in sent for f in split_rtcm3(c.rtcm)] == frames


def test_a_caster_that_refuses_is_an_error() -> None:
    async def go() -> None:
        server, port = await _caster(b"", chunked=False, v1=True)
        async with server:
            await relay(f"ntrip://127.0.0.1:{port}/BASE1", lambda c: None, lambda: 0.0)

    with pytest.raises(ConnectionError, match="refused"):
        asyncio.run(go())


@pytest.mark.integration
def test_a_tcp_base_station_reaches_the_fleet_topic_unretained(mqtt_url: str) -> None:
    from wow_kit.metrics import Metrics
    from wow_kit.mqtt import MqttClient
    from wow_proto import topics

    from tests.support.mqtt import TestClient as Listener

    frames = _frames(5)
    listener = Listener(mqtt_url)
    listener.subscribe(topics.rtk(), qos=0)

    async def base(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        writer.write(b"".join(frames))
        await writer.drain()
        writer.close()

    async def go() -> None:
        server = await asyncio.start_server(base, "127.0.0.1", 0)
        port = server.sockets[0].getsockname()[1]
        mqtt = MqttClient(mqtt_url, client_id="rtk-test", metrics=Metrics("rtk-test"))
        await mqtt.start()
        await mqtt.wait_connected(10)
        async with server:
            await relay(f"tcp://127.0.0.1:{port}", lambda c: mqtt.publish(topics.rtk(), c), lambda: T0)
        await asyncio.sleep(0.3)
        await mqtt.stop()

    try:
        asyncio.run(go())
        msg = listener.expect(5)
    finally:
        listener.close()
    assert not msg.retain
    assert split_rtcm3(RtkCorrection.model_validate_json(msg.payload).rtcm) == frames
