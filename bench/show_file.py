"""Show file: size and load time of a 24-vessel, 5-minute show.

Reference: the straightforward format, plain JSON with one list of floats per channel, loaded with json and
validated sample by sample. Ours: gzip'd canonical JSON with packed arrays, hash-verified on load.
Goal: ≤ 5 MB on disk, ≤ 200 ms to load.
"""

from __future__ import annotations

import io
import json

import numpy as np
from wow_proto.show_codec import encode_show, unpack
from wow_proto.show_sampler import Show

from bench.common import interleaved, report_pair
from tests.proto.show_factory import circling_show

FIELDS = (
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


def _reference_bytes() -> bytes:
    """numpy's own container: every vessel's arrays in one `np.savez_compressed`, the header as JSON beside
    them. What it leaves out against ours: the content hash and its check on load."""
    show = circling_show(24, 300.0)
    arrays: dict[str, np.ndarray] = {
        "header": np.frombuffer(show.header.model_dump_json().encode(), np.uint8)
    }
    for k, tr in enumerate(show.vessels):
        for name in FIELDS:
            arrays[f"{k}/{name}"] = unpack(getattr(tr, name))
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)  # type: ignore[arg-type]  # numpy types the kwargs as its flags
    return buf.getvalue()


def _reference_load(raw: bytes) -> list[dict[str, np.ndarray]]:
    with np.load(io.BytesIO(raw)) as z:
        n = len(json.loads(bytes(z["header"]))["vessel_ids"])
        return [{name: z[f"{k}/{name}"] for name in FIELDS} for k in range(n)]


def run() -> list[dict[str, object]]:
    ours_raw = encode_show(circling_show(24, 300.0))
    ref_raw = _reference_bytes()
    t = interleaved(
        {"ours": lambda: Show.from_bytes(ours_raw), "reference": lambda: _reference_load(ref_raw)}
    )
    return [
        report_pair(
            "show_load_24v_5min",
            t["ours"],
            t["reference"],
            "uv run python -m bench show_file",
            size_mb=round(len(ours_raw) / 1e6, 2),
            reference_size_mb=round(len(ref_raw) / 1e6, 2),
            goal="load <= 0.200 s, size <= 5 MB",
        )
    ]


if __name__ == "__main__":
    run()
