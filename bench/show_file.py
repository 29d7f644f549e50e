"""Show file: size and load time of a 24-vessel, 5-minute show.

Reference: the straightforward format, plain JSON with one list of floats per channel, loaded with json and
validated sample by sample. Ours: gzip'd canonical JSON with packed arrays, hash-verified on load.
Goal: ≤ 5 MB on disk, ≤ 200 ms to load.
"""

from __future__ import annotations

import json

import numpy as np
from wow_proto.show_codec import encode_show, unpack
from wow_proto.show_sampler import Show

from bench.common import report, timeit
from tests.proto.show_factory import circling_show


def _reference_bytes() -> bytes:
    show = circling_show(24, 300.0)
    doc = {"header": json.loads(show.header.model_dump_json()), "vessels": []}
    for tr in show.vessels:
        doc["vessels"].append(
            {
                name: unpack(getattr(tr, name)).tolist()
                for name in (
                    "x_m",
                    "y_m",
                    "heading_rad",
                    "vx_mps",
                    "vy_mps",
                    "yaw_rate_radps",
                    "lights_rgbi",
                    "jet_height_m",
                    "jet_on",
                )
            }
        )
    return json.dumps(doc).encode()


def _reference_load(raw: bytes) -> list[dict[str, np.ndarray]]:
    doc = json.loads(raw)
    return [{name: np.asarray(values) for name, values in v.items()} for v in doc["vessels"]]


def run() -> list[dict[str, object]]:
    ours_raw = encode_show(circling_show(24, 300.0))
    ref_raw = _reference_bytes()
    ours = timeit(lambda: Show.from_bytes(ours_raw), repeat=7)
    ref = timeit(lambda: _reference_load(ref_raw), repeat=3)
    return [
        report(
            "show_load_24v_5min",
            ours["median_s"],
            ref["median_s"],
            size_mb=round(len(ours_raw) / 1e6, 2),
            reference_size_mb=round(len(ref_raw) / 1e6, 2),
            goal="load <= 0.200 s, size <= 5 MB",
        )
    ]


if __name__ == "__main__":
    run()
