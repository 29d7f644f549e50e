"""Small shows for agent tests: a few vessels, a few seconds, known geometry."""

from __future__ import annotations

import math

import numpy as np
from wow_proto.geo import GeoPoint, Polygon
from wow_proto.ids import vessel_ids
from wow_proto.show import ShowHeader
from wow_proto.show_codec import VesselArrays, build_show, encode_show


def line_show(
    n: int = 1,
    duration_s: float = 20.0,
    speed_mps: float = 0.3,
    area_half_m: float = 30.0,
    show_id: str = "00000000-0000-4000-8000-00000000a001",
) -> bytes:
    """Vessels 4 m apart in y, each driving east at speed_mps from x = −3 m, lights red, jet at 2 m."""
    t = np.arange(round(duration_s * 10) + 1) / 10
    tracks = []
    for i, vid in enumerate(vessel_ids(n)):
        x = -3.0 + speed_mps * t
        lights = np.zeros((len(t), 3, 4), dtype=np.uint8)
        lights[:, :, 0], lights[:, :, 3] = 255, 255
        tracks.append(
            VesselArrays(
                vessel_id=vid,
                x_m=x,
                y_m=np.full_like(t, 4.0 * i),
                heading_rad=np.full_like(t, math.pi / 4),
                vx_mps=np.full_like(t, speed_mps),
                vy_mps=np.zeros_like(t),
                yaw_rate_radps=np.zeros_like(t),
                lights_rgbi=lights,
                jet_height_m=np.full_like(t, 2.0),
                jet_on=np.ones(len(t), dtype=np.bool_),
            )
        )
    header = ShowHeader(
        show_id=show_id,
        vessel_ids=vessel_ids(n),
        origin=GeoPoint(lat_deg=46.0, lon_deg=8.95),
        area=Polygon.rectangle(2 * area_half_m, 2 * area_half_m),
        duration_s=duration_s,
        motion_rate_hz=10,
        light_rate_hz=10,
        jet_rate_hz=10,
    )
    return encode_show(build_show(header, tracks))
