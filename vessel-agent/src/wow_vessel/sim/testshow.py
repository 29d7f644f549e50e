"""The built-in SITL test show: five minutes of moving formations for any fleet size, at up to 0.6 m/s.

Every vessel keeps its place on one ring whose parameters move: it turns one way, breathes, sways east and
west, stretches into an ellipse while the whole fleet yaws, turns the other way, and settles. Because all
of it is a smooth transform of a single ring with a fixed order, no two vessels ever cross, at any size.
"""

from __future__ import annotations

import math
import uuid

import numpy as np
import numpy.typing as npt
from wow_proto.geo import GeoPoint, Polygon
from wow_proto.ids import vessel_ids
from wow_proto.show import ShowHeader
from wow_proto.show_codec import VesselArrays, build_show, encode_show

F64 = npt.NDArray[np.float64]
DURATION_S = 300.0
RATE_HZ = 10.0
SPACING_M = 3.0
"""Arc spacing on the ring at rest [m]."""
SHOW_ID = str(uuid.UUID("00000000-0000-4000-8000-000000005117"))


def _window(t: F64, start: float, end: float, ramp: float) -> F64:
    """Smooth 0 → 1 → 0 over [start, end] with smoothstep ramps of the given length [s]."""
    up = np.clip((t - start) / ramp, 0, 1)
    down = np.clip((end - t) / ramp, 0, 1)
    w = np.minimum(up, down)
    return np.asarray(w * w * (3 - 2 * w), dtype=np.float64)


def _integral(rate: F64, dt: float) -> F64:
    return np.concatenate([[0.0], np.cumsum((rate[1:] + rate[:-1]) / 2 * dt)])


def ring_radius_m(n: int) -> float:
    return max(4.0, n * SPACING_M / (2 * math.pi))


def formation(n: int, t: F64) -> tuple[F64, F64, F64]:
    """Positions x (T, n), y (T, n) [m; local ENU] and the common heading (T,) [rad] at times t [s]."""
    dt = float(t[1] - t[0])
    r0 = ring_radius_m(n)
    spin = 0.42 / r0 * (_window(t, 10, 115, 10) - _window(t, 200, 280, 10))
    theta = _integral(spin, dt)
    # Shape changes are in metres, not fractions of the ring, so a big fleet moves no faster than a small one.
    breathe = min(1.0, 0.15 * r0) * np.sin(2 * math.pi * (t - 120) / 20) * _window(t, 120, 160, 5)
    sway = 2.0 * np.sin(2 * math.pi * (t - 160) / 40) * _window(t, 160, 200, 10)
    stretch = min(1.5, 0.2 * r0) * _window(t, 205, 265, 15)
    heading = 0.6 * _window(t, 215, 290, 20)
    angles = 2 * math.pi * np.arange(n) / n
    arg = angles[None, :] + theta[:, None]
    radius = r0 + breathe
    x = sway[:, None] + (radius + stretch)[:, None] * np.cos(arg)
    y = (radius - stretch)[:, None] * np.sin(arg)
    return x, y, heading


def _lights(n: int, t: F64) -> npt.NDArray[np.uint8]:
    """A colour chase round the ring, one hue per zone offset by a third of a turn (T, n, 3, 4)."""
    phase = (np.arange(n)[None, :] / n + t[:, None] / 20.0) % 1.0
    out = np.zeros((len(t), n, 3, 4), dtype=np.uint8)
    for zone in range(3):
        hue = (phase + zone / 3) % 1.0
        for ch, shift in enumerate((0.0, 1 / 3, 2 / 3)):
            out[:, :, zone, ch] = (127.5 * (1 + np.cos(2 * math.pi * (hue - shift)))).astype(np.uint8)
        out[:, :, zone, 3] = 200
    return out


def build(n: int, duration_s: float = DURATION_S) -> bytes:
    """The encoded show for n vessels (the first duration_s of it) [s; show time]."""
    t = np.arange(round(duration_s * RATE_HZ) + 1) / RATE_HZ
    x, y, psi = formation(n, t)
    vx, vy = np.gradient(x, t, axis=0), np.gradient(y, t, axis=0)
    r = np.gradient(psi, t)
    lights = _lights(n, t)
    jet = 3.0 + 2.0 * np.sin(2 * math.pi * t / 8)
    ids = vessel_ids(n)
    half = ring_radius_m(n) * 1.3 + 3.0 + 6.0
    header = ShowHeader(
        show_id=SHOW_ID,
        vessel_ids=ids,
        origin=GeoPoint(lat_deg=46.0, lon_deg=8.95),
        area=Polygon.rectangle(2 * half + 6.0, 2 * half),
        duration_s=duration_s,
        motion_rate_hz=RATE_HZ,
        light_rate_hz=RATE_HZ,
        jet_rate_hz=RATE_HZ,
        compiler_version="wow-vessel testshow 1",
    )
    tracks = [
        VesselArrays(
            vessel_id=vid,
            x_m=x[:, i],
            y_m=y[:, i],
            heading_rad=psi,
            vx_mps=vx[:, i],
            vy_mps=vy[:, i],
            yaw_rate_radps=r,
            lights_rgbi=lights[:, i],
            jet_height_m=jet,
            jet_on=np.ones(len(t), dtype=np.bool_),
        )
        for i, vid in enumerate(ids)
    ]
    return encode_show(build_show(header, tracks))
