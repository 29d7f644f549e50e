"""The show compiler (issue 6): full compiles and single-edit recompiles, ours against the plain way.

- Full compile of a 24-vessel and a 200-vessel 5-minute show (goals ≤ 1 s and ≤ 10 s); the reference renders
  sample by sample, vessel by vessel (bench/compile_reference.py).
- One clip edited, recompiled end to end through REST (POST /v1/compile, job run by a worker, polled to done;
  goal ≤ 200 ms), against the same request to a planner with cold caches (a full compile every time).
- The show-file size against the foundation's bound for 24 vessels and 5 minutes.
"""

from __future__ import annotations

import copy
import statistics
import time
import uuid
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Any

from fastapi.testclient import TestClient
from wow_planner.app import create_app
from wow_planner.compile.audio import AudioContext
from wow_planner.compile.compiler import Compiler
from wow_planner.settings import PlannerSettings
from wow_proto.project import Project
from wow_proto.show_codec import encode_show

from bench.common import report
from bench.compile_reference import compile_reference

TOKEN = {"Authorization": "Bearer bench-token-0123"}
SIZE_BOUND_MB = 5.0
"""The foundation's bound for a 24-vessel, 5-minute show file [MB]."""


def bench_project(n: int, duration_s: float = 300.0) -> Project:
    """Formations every 40 s joined by 20 s transitions; a light clip of a different effect every 20 s."""
    shapes = ["circle", "grid", "star", "ellipse", "polygon", "line"]
    scale = max(14.0, n * 2.6 / 3.14)
    motion: list[dict[str, Any]] = []
    light: list[dict[str, Any]] = []
    t = 0.0
    while t + 40 <= duration_s:
        shape: dict[str, Any] = {"kind": shapes[len(motion) % len(shapes)]}
        motion.append(_clip(t, 40, {"shape": shape, "scale_m": scale}))
        t += 60
    effects = [
        {"kind": "solid", "color": "#ff0000"},
        {"kind": "fade"},
        {"kind": "strobe"},
        {"kind": "pulse"},
        {"kind": "rainbow"},
        {"kind": "gradient"},
    ]
    for k in range(int(duration_s // 20)):
        light.append(_clip(20.0 * k, 20, {"effect": effects[k % len(effects)]}))
    transitions = [_clip(m["start_s"] + 40, 20, {"mode": "lsap"}) for m in motion[:-1]]
    jets = [_clip(0, duration_s, {"mode": "on", "height_m": 3.0})]
    side = 2 * scale + 30
    return Project.model_validate(
        {
            "id": str(uuid.uuid4()),
            "name": f"bench {n}",
            "duration_s": duration_s,
            "fleet": {
                "vessel_count": n,
                "area": {
                    "points": [
                        {"x_m": -side, "y_m": -side},
                        {"x_m": side, "y_m": -side},
                        {"x_m": side, "y_m": side},
                        {"x_m": -side, "y_m": side},
                    ]
                },
            },
            "tracks": {"motion": motion, "transition": transitions, "light": light, "jet": jets},
        }
    )


def _clip(start: float, duration: float, params: dict[str, Any]) -> dict[str, Any]:
    return {"id": str(uuid.uuid4()), "start_s": start, "duration_s": duration, "params": params}


def full(n: int, goal_s: float) -> dict[str, object]:
    proj = bench_project(n)
    audio = AudioContext.silence()
    ours = []
    for _ in range(3):
        t0 = time.perf_counter()
        raw = encode_show(Compiler().compile(proj, audio).show)
        ours.append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    compile_reference(proj)
    ref = time.perf_counter() - t0
    extra: dict[str, object] = {"goal": f"<= {goal_s} s", "size_mb": round(len(raw) / 1e6, 3)}
    if n == 24:
        extra["size_goal"] = f"<= {SIZE_BOUND_MB} MB"
    return report(f"compile_full_{n}v_5min", statistics.median(ours), ref, **extra)


def _edit_roundtrip(client: TestClient, body: dict[str, Any], k: int) -> float:
    doc = copy.deepcopy(body)
    doc["project"]["tracks"]["light"][k % 10]["params"]["effect"] = {
        "kind": "solid",
        "color": f"#00{k % 256:02x}ff",
    }
    t0 = time.perf_counter()
    job = client.post("/v1/compile", json=doc, headers=TOKEN).json()["job_id"]
    while client.get(f"/v1/jobs/{job}").json()["state"] not in ("done", "failed"):
        time.sleep(0.002)
    return time.perf_counter() - t0


def edit_through_rest(redis_url: str = "redis://127.0.0.1:6379/0") -> dict[str, object]:
    body = {"project": bench_project(24).model_dump(mode="json")}
    with TemporaryDirectory() as tmp:
        settings = PlannerSettings(
            dev_mode=True,
            api_token="bench-token-0123",
            redis_url=redis_url,
            mqtt_url=None,
            data_dir=Path(tmp),
            redis_prefix=f"wowbench-{uuid.uuid4().hex[:8]}",
        )
        with TestClient(create_app(settings)) as client:
            _edit_roundtrip(client, body, 0)  # the first compile fills the caches
            ours = [_edit_roundtrip(client, body, k) for k in range(1, 16)]
            svc = client.app.state.planner  # type: ignore[attr-defined]
            cold = []
            for k in range(3):
                svc.compiler = Compiler()  # cold caches: what a planner without incremental compile does
                cold.append(_edit_roundtrip(client, body, 100 + k))
    return report(
        "compile_edit_rest_24v_5min",
        statistics.median(ours),
        statistics.median(cold),
        p90_s=round(sorted(ours)[int(0.9 * len(ours))], 4),
        goal="<= 0.2 s",
    )


def run() -> list[dict[str, object]]:
    return [full(24, 1.0), full(200, 10.0), edit_through_rest()]


if __name__ == "__main__":
    run()
