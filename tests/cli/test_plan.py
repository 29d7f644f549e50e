"""`wow plan swap`: one JSON summary on stdout, and trajectories whose separation really holds."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np


def test_plan_swap_writes_verified_trajectories(tmp_path: Path) -> None:
    out = tmp_path / "swap.json"
    proc = subprocess.run(
        [sys.executable, "-m", "wow_cli", "plan", "swap", "--vessels", "12", "--json", "--out", str(out)],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    summary = json.loads(proc.stdout)
    assert set(summary) >= {
        "vessels",
        "elapsed_s",
        "min_separation_m",
        "max_speed_mps",
        "max_accel_mps2",
        "method",
    }
    assert summary["vessels"] == 12
    data = json.loads(out.read_text())
    assert len(data) == 12
    arr = np.array(data)  # (N, K, 3): t, x, y
    dt = np.diff(arr[0, :, 0])
    assert np.all(dt <= 0.1 + 1e-9)
    pos = arr[..., 1:]
    d = pos[:, None] - pos[None, :]
    dist = np.hypot(d[..., 0], d[..., 1])
    dist[np.arange(12), np.arange(12)] = np.inf
    assert dist.min() >= 1.0
    assert dist.min() >= summary["min_separation_m"] - 1e-3
    speed = np.hypot(*np.diff(pos, axis=1).transpose(2, 0, 1)) / dt[0]
    assert speed.max() <= summary["max_speed_mps"] + 1e-3 <= 0.8 + 1e-3
    # Every path crosses the centre: start and end are antipodal.
    assert np.allclose(pos[:, 0], -pos[:, -1], atol=1e-3)
