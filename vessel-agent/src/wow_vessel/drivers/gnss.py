"""The u-blox ZED-F9P on a UART: UBX configuration out, NAV-PVT and NAV-TIMEGPS in, RTCM3 corrections out.

pyubx2 builds and parses every message; this module only frames the byte stream (a UART delivers bytes,
not messages: a frame may arrive in pieces, a line glitch may corrupt one, and a false sync inside a
payload must not swallow the frames after it) and turns a navigation solution into the agent's GnssFix on
GPS time and the show's local ENU frame.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Protocol

import numpy as np
import pymap3d
from pyubx2 import SET_LAYER_RAM, TXN_NONE, VALCKSUM, UBXMessage, UBXReader
from pyubx2.exceptions import UBXMessageError, UBXParseError, UBXStreamError, UBXTypeError
from wow_proto.geo import GeoPoint

from wow_vessel.backend import GnssFix

log = logging.getLogger(__name__)
SYNC = b"\xb5\x62"
MAX_PAYLOAD = 2048
"""Longer than any message this receiver is configured to send: a bigger length field is a false sync."""
WEEK_S = 604_800
NAV_RATE_MS = 100
"""10 Hz navigation [ms]."""


class Carrier(StrEnum):
    """NAV-PVT carrSoln: the RTK state."""

    NONE = "none"
    FLOAT = "float"
    FIXED = "fixed"


class SerialPort(Protocol):
    """What the driver needs of a UART (pyserial's Serial, or a pseudo-terminal's file in the emulator)."""

    def read(self, size: int = 1) -> bytes: ...

    def write(self, data: bytes) -> int | None: ...


def configuration(uart: int = 1) -> bytes:
    """CFG-VALSET (RAM layer) for 10 Hz navigation, NAV-PVT and NAV-TIMEGPS out every epoch, RTCM3 in, UBX
    only out (no NMEA chatter on the port the agent reads)."""
    port = f"UART{uart}"
    data = [
        ("CFG_RATE_MEAS", NAV_RATE_MS),
        ("CFG_RATE_NAV", 1),
        (f"CFG_MSGOUT_UBX_NAV_PVT_{port}", 1),
        (f"CFG_MSGOUT_UBX_NAV_TIMEGPS_{port}", 1),
        (f"CFG_{port}INPROT_UBX", 1),
        (f"CFG_{port}INPROT_RTCM3X", 1),
        (f"CFG_{port}OUTPROT_UBX", 1),
        (f"CFG_{port}OUTPROT_NMEA", 0),
    ]
    return bytes(UBXMessage.config_set(SET_LAYER_RAM, TXN_NONE, data).serialize())


@dataclass
class FramerStats:
    frames: int = 0
    bad_frames: int = 0
    """Checksum failures, false syncs and frames pyubx2 refused [1]."""
    garbage_bytes: int = 0
    """Bytes outside any frame [1]."""


@dataclass
class UbxFramer:
    """Bytes in, parsed UBX messages out; resynchronises on the next sync after a bad frame."""

    stats: FramerStats = field(default_factory=FramerStats)
    _buf: bytearray = field(default_factory=bytearray)

    def feed(self, data: bytes) -> list[UBXMessage]:
        self._buf += data
        out: list[UBXMessage] = []
        while True:
            start = self._buf.find(SYNC)
            if start < 0:
                keep = 1 if self._buf.endswith(SYNC[:1]) else 0  # half a sync may finish next read
                self.stats.garbage_bytes += len(self._buf) - keep
                del self._buf[: len(self._buf) - keep]
                return out
            self.stats.garbage_bytes += start
            del self._buf[:start]
            if len(self._buf) < 6:
                return out
            length = int.from_bytes(self._buf[4:6], "little")
            if length > MAX_PAYLOAD:
                self._reject()
                continue
            if len(self._buf) < length + 8:
                return out
            msg = self._parse(bytes(self._buf[: length + 8]))
            if msg is None:
                self._reject()
                continue
            del self._buf[: length + 8]
            self.stats.frames += 1
            out.append(msg)

    def _reject(self) -> None:
        """Drop the sync that led nowhere; the next one may be a real frame inside what was read."""
        self.stats.bad_frames += 1
        del self._buf[:2]

    @staticmethod
    def _parse(frame: bytes) -> UBXMessage | None:
        try:
            parsed = UBXReader.parse(frame, validate=VALCKSUM)
        except (UBXParseError, UBXMessageError, UBXTypeError, UBXStreamError) as exc:
            log.debug("bad UBX frame: %s", exc)
            return None
        return parsed if isinstance(parsed, UBXMessage) else None


@dataclass(frozen=True)
class Pvt:
    """One NAV-PVT, in SI units."""

    itow_ms: int
    """GPS time of week of the navigation epoch [ms]."""
    fix_type: int
    """0 none, 2 2-D, 3 3-D, 4 GNSS + dead reckoning, 5 time only [1]."""
    fix_ok: bool
    carrier: Carrier
    num_sv: int
    lat_deg: float
    lon_deg: float
    height_m: float
    """Above the ellipsoid [m]."""
    h_acc_m: float
    v_acc_m: float
    vel_ned_mps: tuple[float, float, float]
    s_acc_mps: float
    time_valid: bool
    """validTime and fullyResolved: the receiver vouches for its time of week."""

    @classmethod
    def of(cls, m: UBXMessage) -> Pvt:
        return cls(
            itow_ms=int(m.iTOW),
            fix_type=int(m.fixType),
            fix_ok=bool(m.gnssFixOk),
            carrier=(Carrier.NONE, Carrier.FLOAT, Carrier.FIXED)[min(int(m.carrSoln), 2)],
            num_sv=int(m.numSV),
            lat_deg=float(m.lat),
            lon_deg=float(m.lon),
            height_m=float(m.height) / 1000.0,
            h_acc_m=float(m.hAcc) / 1000.0,
            v_acc_m=float(m.vAcc) / 1000.0,
            vel_ned_mps=(float(m.velN) / 1000.0, float(m.velE) / 1000.0, float(m.velD) / 1000.0),
            s_acc_mps=float(m.sAcc) / 1000.0,
            time_valid=bool(m.validTime) and bool(m.fullyResolved),
        )

    @property
    def usable(self) -> bool:
        """A 3-D fix the receiver calls good (3-D or 3-D with dead reckoning)."""
        return self.fix_ok and self.fix_type in (3, 4)


@dataclass(frozen=True)
class GpsWeekTime:
    """One NAV-TIMEGPS: the week, its time and the leap seconds, with the receiver's validity flags."""

    week: int
    itow_ms: int
    ftow_ns: int
    leap_s: int
    week_valid: bool
    tow_valid: bool
    leap_valid: bool

    @classmethod
    def of(cls, m: UBXMessage) -> GpsWeekTime:
        return cls(
            week=int(m.week),
            itow_ms=int(m.iTOW),
            ftow_ns=int(m.fTOW),
            leap_s=int(m.leapS),
            week_valid=bool(m.weekValid),
            tow_valid=bool(m.towValid),
            leap_valid=bool(m.leapSValid),
        )

    @property
    def gps_s(self) -> float:
        """[s; GPS time since the GPS epoch]"""
        return self.week * WEEK_S + self.itow_ms / 1000.0 + self.ftow_ns * 1e-9


def epoch_gps_s(pvt: Pvt, week: GpsWeekTime) -> float:
    """GPS time of a PVT's epoch [s]. NAV-PVT carries only the time of week; the week comes from the
    latest NAV-TIMEGPS, one week on if the PVT's time of week has wrapped past it (the rollover at the end
    of a week can put a new week's PVT before the TIMEGPS that says so)."""
    w = week.week
    if pvt.itow_ms < week.itow_ms - WEEK_S * 500:  # more than half a week behind: it wrapped
        w += 1
    elif pvt.itow_ms > week.itow_ms + WEEK_S * 500:  # a PVT of the old week after the new TIMEGPS
        w -= 1
    return w * WEEK_S + pvt.itow_ms / 1000.0


def to_enu(pvt: Pvt, origin: GeoPoint) -> tuple[np.ndarray, np.ndarray]:
    """Position [m; local ENU about the show origin] and velocity [m/s; ENU] of a PVT."""
    e, n, _up = pymap3d.geodetic2enu(
        pvt.lat_deg, pvt.lon_deg, pvt.height_m, origin.lat_deg, origin.lon_deg, origin.alt_m
    )
    vn, ve, _down = pvt.vel_ned_mps
    return np.array([float(e), float(n)]), np.array([ve, vn])


@dataclass
class GnssState:
    """What the receiver last said, for telemetry and the failsafes."""

    pvt: Pvt | None = None
    week: GpsWeekTime | None = None
    fixes: int = 0
    rejected: int = 0
    """Solutions without a usable fix or without a trusted GPS time [1]."""


class GnssReceiver:
    """The driver: configure once, then poll the port for fixes and hand it RTCM."""

    def __init__(self, port: SerialPort, origin: GeoPoint, read_size: int = 4096, uart: int = 1) -> None:
        self.port, self.origin, self.read_size, self.uart = port, origin, read_size, uart
        self.framer = UbxFramer()
        self.state = GnssState()

    def configure(self) -> None:
        self.port.write(configuration(self.uart))

    def write_rtcm(self, frame: bytes) -> None:
        """An RTCM3 correction frame, as received from the link, to the receiver."""
        self.port.write(frame)

    def poll(self) -> list[GnssFix]:
        """Read what the port has and return the usable fixes in it, oldest first."""
        data = self.port.read(self.read_size)
        return list(self.handle(self.framer.feed(data))) if data else []

    def handle(self, messages: Iterable[UBXMessage]) -> Iterable[GnssFix]:
        for m in messages:
            if m.identity == "NAV-TIMEGPS":
                self.state.week = GpsWeekTime.of(m)
            elif m.identity == "NAV-PVT":
                fix = self._fix(Pvt.of(m))
                if fix is not None:
                    yield fix

    def _fix(self, pvt: Pvt) -> GnssFix | None:
        self.state.pvt = pvt
        week = self.state.week
        if not pvt.usable or not pvt.time_valid or week is None or not week.week_valid:
            self.state.rejected += 1
            return None
        pos, vel = to_enu(pvt, self.origin)
        self.state.fixes += 1
        return GnssFix(
            t_s=epoch_gps_s(pvt, week),
            pos_m=pos,
            vel_mps=vel,
            pos_std_m=max(pvt.h_acc_m, 1e-3),
            vel_std_mps=max(pvt.s_acc_mps, 1e-3),
        )
