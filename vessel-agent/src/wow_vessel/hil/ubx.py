"""What the emulated ZED-F9P sends: NAV-PVT and NAV-TIMEGPS bytes built by pyubx2 from a simulated fix."""

from __future__ import annotations

import datetime as dt
import math
from dataclasses import dataclass

import numpy as np
import pymap3d
from pyubx2 import GET, UBXMessage
from wow_proto.geo import GeoPoint
from wow_proto.timebase import GPS_UTC_LEAP_S, unix_from_gps

WEEK_S = 604_800


@dataclass(frozen=True)
class EpochFix:
    """One navigation epoch as the receiver reports it; pos/vel None when it has no fix."""

    gps_s: float
    """The epoch [s; GPS time]"""
    pos_m: np.ndarray | None
    """[m; local ENU]"""
    vel_mps: np.ndarray | None
    """[m/s; local ENU]"""
    pos_std_m: float = 0.01
    vel_std_mps: float = 0.02
    rtk_fixed: bool = True


def _week_tow_ms(gps_s: float) -> tuple[int, int]:
    ms = round(gps_s * 1000)
    return ms // (WEEK_S * 1000), ms % (WEEK_S * 1000)


def nav_timegps(gps_s: float) -> bytes:
    week, tow = _week_tow_ms(gps_s)
    msg = UBXMessage(
        "NAV", "NAV-TIMEGPS", GET, iTOW=tow, fTOW=0, week=week, leapS=int(GPS_UTC_LEAP_S),
        towValid=1, weekValid=1, leapSValid=1, tAcc=20,
    )  # fmt: skip
    return bytes(msg.serialize())


def nav_pvt(fix: EpochFix, origin: GeoPoint) -> bytes:
    """NAV-PVT for one epoch: a carrier-fixed (or float) 3-D fix, or fixType 0 when there is none."""
    _, tow = _week_tow_ms(fix.gps_s)

    utc = dt.datetime.fromtimestamp(unix_from_gps(round(fix.gps_s * 1000) / 1000), dt.UTC)
    common = {
        "iTOW": tow, "year": utc.year, "month": utc.month, "day": utc.day, "hour": utc.hour,
        "min": utc.minute, "second": utc.second, "nano": utc.microsecond * 1000, "validDate": 1,
        "validTime": 1, "fullyResolved": 1, "tAcc": 20, "numSV": 24, "pDOP": 1.2,
    }  # fmt: skip
    if fix.pos_m is None or fix.vel_mps is None:
        return bytes(UBXMessage("NAV", "NAV-PVT", GET, **common, fixType=0, gnssFixOk=0).serialize())
    lat, lon, h = pymap3d.enu2geodetic(
        float(fix.pos_m[0]), float(fix.pos_m[1]), 0.0, origin.lat_deg, origin.lon_deg, origin.alt_m
    )
    ve, vn = float(fix.vel_mps[0]), float(fix.vel_mps[1])
    msg = UBXMessage(
        "NAV", "NAV-PVT", GET, **common, fixType=3, gnssFixOk=1, diffSoln=1,
        carrSoln=2 if fix.rtk_fixed else 1, lat=float(lat), lon=float(lon),
        height=round(float(h) * 1000), hMSL=round(float(h) * 1000), hAcc=max(1, round(fix.pos_std_m * 1000)),
        vAcc=max(1, round(fix.pos_std_m * 1500)), velN=round(vn * 1000), velE=round(ve * 1000), velD=0,
        gSpeed=round(math.hypot(ve, vn) * 1000), headMot=math.degrees(math.atan2(ve, vn)) % 360,
        sAcc=max(1, round(fix.vel_std_mps * 1000)), headAcc=1.0,
    )  # fmt: skip
    return bytes(msg.serialize())
