"""Build synthetic shows for tests and benchmarks."""

from __future__ import annotations

import numpy as np
from wow_proto.geo import GeoPoint, Polygon
from wow_proto.ids import vessel_ids
from wow_proto.show import ShowFile, ShowHeader
from wow_proto.show_codec import VesselArrays, build_show


def circling_show(
    n_vessels: int,
    duration_s: float,
    *,
    motion_hz: float = 10.0,
    light_hz: float = 20.0,
    jet_hz: float = 20.0,
    seed: int = 0,
) -> ShowFile:
    """Vessels on a slowly turning 20 m circle with busy, partly random lights: a size worst case."""
    rng = np.random.default_rng(seed)
    ids = vessel_ids(n_vessels)
    header = ShowHeader(
        show_id="synthetic",
        vessel_ids=ids,
        origin=GeoPoint(lat_deg=47.0, lon_deg=8.0),
        area=Polygon.rectangle(80.0, 80.0),
        duration_s=duration_s,
        motion_rate_hz=motion_hz,
        light_rate_hz=light_hz,
        jet_rate_hz=jet_hz,
    )
    t = np.linspace(0.0, duration_s, header.samples(motion_hz))
    omega = 0.02
    arrays = []
    for i, vid in enumerate(ids):
        phase = 2 * np.pi * i / n_vessels + omega * t
        n_light, n_jet = header.samples(light_hz), header.samples(jet_hz)
        lights = rng.integers(0, 256, size=(n_light, 3, 4), dtype=np.uint8)
        arrays.append(
            VesselArrays(
                vessel_id=vid,
                x_m=20 * np.cos(phase),
                y_m=20 * np.sin(phase),
                heading_rad=phase + np.pi / 2,
                vx_mps=-20 * omega * np.sin(phase),
                vy_mps=20 * omega * np.cos(phase),
                yaw_rate_radps=np.full_like(t, omega),
                lights_rgbi=lights,
                jet_height_m=3 + 2 * np.sin(np.linspace(0, 20, n_jet)),
                jet_on=np.linspace(0, 20, n_jet) % 2 < 1,
            )
        )
    return build_show(header, arrays)
