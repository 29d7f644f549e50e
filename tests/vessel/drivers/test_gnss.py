"""The ZED-F9P driver against generated UBX byte streams: framing, bad bytes, fix states and GPS time."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pyubx2 import GET, SET, UBXMessage, UBXReader
from wow_proto.geo import GeoPoint
from wow_vessel.drivers.gnss import Carrier, GnssReceiver, UbxFramer, configuration, epoch_gps_s

ORIGIN = GeoPoint(lat_deg=46.0, lon_deg=8.95, alt_m=300.0)
WEEK = 2400


def pvt(
    itow_ms: int, *, lat: float = 46.0, lon: float = 8.95, fix: int = 3, carr: int = 2, ok: int = 1
) -> bytes:
    return bytes(
        UBXMessage(
            "NAV", "NAV-PVT", GET, iTOW=itow_ms, validDate=1, validTime=1, fullyResolved=1, fixType=fix,
            gnssFixOk=ok, carrSoln=carr, numSV=22, lat=lat, lon=lon, height=300_000, hMSL=250_000,
            hAcc=14, vAcc=20, velN=300, velE=-100, velD=0, sAcc=30, pDOP=1.1,
        ).serialize()
    )  # fmt: skip


def timegps(itow_ms: int, week: int = WEEK) -> bytes:
    msg = UBXMessage(
        "NAV", "NAV-TIMEGPS", GET, iTOW=itow_ms, fTOW=0, week=week, leapS=18,
        towValid=1, weekValid=1, leapSValid=1, tAcc=15,
    )  # fmt: skip
    return bytes(msg.serialize())


class Port:
    """A UART that hands out what was queued, in the chunks given."""

    def __init__(self, chunks: list[bytes]) -> None:
        self.chunks, self.written = list(chunks), b""

    def read(self, size: int = 1) -> bytes:
        return self.chunks.pop(0) if self.chunks else b""

    def write(self, data: bytes) -> int:
        self.written += data
        return len(data)


def stream(n: int = 20, t0_ms: int = 100_000_000) -> bytes:
    return b"".join(timegps(t0_ms + 100 * k) + pvt(t0_ms + 100 * k) for k in range(n))


def _fixes(chunks: list[bytes]) -> list[float]:
    rx = GnssReceiver(Port(chunks), ORIGIN)
    out = []
    for _ in chunks:
        out += [f.t_s for f in rx.poll()]
    return out


def test_the_configuration_is_a_valset_the_receiver_understands() -> None:
    msg = UBXReader.parse(configuration(), msgmode=SET)
    assert msg.identity == "CFG-VALSET"
    assert msg.CFG_RATE_MEAS == 100 and msg.CFG_MSGOUT_UBX_NAV_PVT_UART1 == 1
    assert msg.CFG_UART1INPROT_RTCM3X == 1 and msg.CFG_UART1OUTPROT_NMEA == 0


@settings(max_examples=100, deadline=None)
@given(st.lists(st.integers(1, 300), min_size=1, max_size=40))
def test_frames_split_anywhere_give_the_same_fixes(cuts: list[int]) -> None:
    raw = stream()
    chunks, at = [], 0
    for c in cuts:
        chunks.append(raw[at : at + c])
        at += c
    chunks.append(raw[at:])
    whole = _fixes([raw])
    assert len(whole) == 20 and _fixes(chunks) == whole
    assert whole[0] == pytest.approx(WEEK * 604_800 + 100_000.0)


def test_garbage_truncated_and_corrupt_frames_are_counted_and_skipped() -> None:
    good = stream(3)
    corrupt = bytearray(pvt(100_000_350))
    corrupt[40] ^= 0xFF  # a payload byte: the checksum no longer matches
    false_sync = b"\xb5\x62\x01\x07\xff\xff"  # a length no receiver message has
    raw = b"\x00noise\xb5" + good[:50] + bytes(corrupt) + false_sync + good
    framer = UbxFramer()
    messages = framer.feed(raw)
    assert [m.identity for m in messages].count("NAV-PVT") == 3
    assert framer.stats.bad_frames >= 2 and framer.stats.garbage_bytes > 0


def test_no_fix_and_rtk_float_are_told_apart() -> None:
    rx = GnssReceiver(Port([timegps(1000) + pvt(1000, fix=0, ok=0) + pvt(1100, carr=1)]), ORIGIN)
    fixes = rx.poll()
    assert len(fixes) == 1 and rx.state.rejected == 1
    assert rx.state.pvt is not None and rx.state.pvt.carrier is Carrier.FLOAT


def test_the_week_rolls_over_with_the_time_of_week() -> None:
    end = 604_800_000 - 100
    rx = GnssReceiver(Port([timegps(end) + pvt(end) + pvt(0) + timegps(0, WEEK + 1) + pvt(100)]), ORIGIN)
    t = [f.t_s for f in rx.poll()]
    assert t == pytest.approx([(WEEK + 1) * 604_800 - 0.1, (WEEK + 1) * 604_800, (WEEK + 1) * 604_800 + 0.1])
    assert rx.state.week is not None
    assert epoch_gps_s(rx.state.pvt, rx.state.week) == pytest.approx((WEEK + 1) * 604_800 + 0.1)  # type: ignore[arg-type]


def test_positions_are_local_enu_about_the_show_origin_and_rtcm_goes_to_the_receiver() -> None:
    port = Port([timegps(1000) + pvt(1000, lat=46.0001, lon=8.95)])
    rx = GnssReceiver(port, ORIGIN)
    (fix,) = rx.poll()
    assert fix.pos_m[0] == pytest.approx(0.0, abs=1e-3) and fix.pos_m[1] == pytest.approx(11.11, abs=0.02)
    assert list(fix.vel_mps) == pytest.approx([-0.1, 0.3]) and fix.pos_std_m == pytest.approx(0.014)
    rtcm = b"\xd3\x00\x13" + bytes(19) + b"\x00\x00\x00"
    rx.configure()
    rx.write_rtcm(rtcm)
    assert port.written.endswith(rtcm) and port.written.startswith(configuration())
