"""The show compiler (issue 6): full compiles and single-edit recompiles, ours against the plain way.

- Full compile of a 24-vessel and a 200-vessel 5-minute show (goals ≤ 1 s and ≤ 10 s); the reference renders
  sample by sample, vessel by vessel (bench/compile_reference.py).
- One clip edited, recompiled end to end through REST (POST /v1/compile, job run by a worker, polled to done;
  goal ≤ 200 ms), against the same request to a planner with cold caches (a full compile every time).
- The show-file size against the foundation's bound for 24 vessels and 5 minutes.
"""

from __future__ import annotations

import copy
import time
import uuid
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Any

import numpy as np
from fastapi.testclient import TestClient
from wow_planner.app import create_app
from wow_planner.compile.audio import AudioContext
from wow_planner.compile.compiler import Compiler
from wow_planner.settings import PlannerSettings
from wow_proto.project import Project
from wow_proto.show_codec import decode_show, encode_show, unpack

from bench.common import Timing, interleaved, machine, report_pair
from bench.compile_reference import InvalidShowError, compile_reference

TOKEN = {"Authorization": "Bearer bench-token-0123"}
COMMAND = "uv run python -m bench compile"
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
    """Both compilers from the project to the encoded show file, the same warm-up, five interleaved rounds;
    both validate before they encode. The light tracks of the two must agree."""
    proj = bench_project(n)
    audio = AudioContext.silence()
    try:
        compile_reference(proj)
    except InvalidShowError as exc:
        return _reference_invalid(n, proj, audio, goal_s, str(exc))
    t = interleaved(
        {
            "ours": lambda: encode_show(Compiler().compile(proj, audio).show),
            "reference": lambda: compile_reference(proj),
        }
    )
    raw = encode_show(Compiler().compile(proj, audio).show)
    ours_lights = np.stack([unpack(v.lights_rgbi) for v in decode_show(raw).vessels])
    ref_lights = np.stack([unpack(v.lights_rgbi) for v in decode_show(compile_reference(proj)).vessels])
    extra: dict[str, object] = {
        "goal": f"<= {goal_s} s",
        "size_mb": round(len(raw) / 1e6, 3),
        # Ours commands each light its driver latency early (the reference does not): compare shapes of
        # agreement, not bytes.
        "light_samples_equal": f"{float(np.mean(np.all(ours_lights == ref_lights, axis=(2, 3)))):.3f}",
    }
    if n == 24:
        extra["size_goal"] = f"<= {SIZE_BOUND_MB} MB"
    return report_pair(f"compile_full_{n}v_5min", t["ours"], t["reference"], COMMAND, **extra)


def _reference_invalid(
    n: int, proj: Project, audio: AudioContext, goal_s: float, why: str
) -> dict[str, object]:
    """The reference refuses a project its own validator breaks (it has no blending of the steps a hull
    cannot fly): it is reported as invalid, not timed as a win, and ours is timed alone."""
    t = interleaved({"ours": lambda: encode_show(Compiler().compile(proj, audio).show)})
    report = Compiler().compile(proj, audio).report
    row: dict[str, object] = {
        "bench": f"compile_full_{n}v",
        "ours": t["ours"].text(),
        "ours_valid": report.ok,
        "ours_violations": len(report.violations),
        "reference": f"invalid show ({why}): not timed",
        "ratio": None,
        "rounds": len(t["ours"].samples),
        "goal": f"<= {goal_s} s",
        "command": COMMAND,
        "date": time.strftime("%Y-%m-%d"),
        "machine": machine(),
    }
    print(row, flush=True)
    return row


def _edit_roundtrip(client: TestClient, body: dict[str, Any], k: int) -> float:
    doc = copy.deepcopy(body)
    doc["project"]["tracks"]["light"][k % 10]["params"]["effect"] = {
        "kind": "solid",
        "color": f"#00{k % 256:02x}ff",
    }
    t0 = time.perf_counter()
    job = client.post("/v1/compile", json=doc, headers=TOKEN).json()["job_id"]
    while client.get(f"/v1/jobs/{job}", headers=TOKEN).json()["state"] not in ("done", "failed"):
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
            svc = client.app.state.planner  # type: ignore[attr-defined]
            warm = svc.compiler
            ours: list[float] = []
            cold: list[float] = []
            for k in range(16):  # round 0 is the warm-up of both sides
                svc.compiler = warm
                t_ours = _edit_roundtrip(client, body, 2 * k)
                svc.compiler = Compiler()  # cold caches: what a planner without incremental compile does
                t_cold = _edit_roundtrip(client, body, 2 * k + 1)
                if k:
                    ours.append(t_ours)
                    cold.append(t_cold)
    return report_pair(
        "compile_edit_rest_24v_5min",
        Timing(tuple(ours)),
        Timing(tuple(cold)),
        COMMAND,
        ours_p90_s=round(sorted(ours)[int(0.9 * len(ours))], 4),
        goal="ours <= 0.2 s",
    )


def edit_in_process() -> dict[str, object]:
    """One motion clip's scale edited, recompiled in process: ours incremental (its caches warm, as in the
    planner service) against a full compile of the same edited project by a fresh compiler. Each round
    edits to a new value, so nothing is served from a cache of the result itself."""
    proj = bench_project(24)
    audio = AudioContext.silence()
    warm = Compiler()
    warm.compile(proj, audio)
    edits = iter(range(1, 10_000))

    def edited() -> Project:
        k = next(edits)
        doc = proj.model_dump(mode="json")
        doc["tracks"]["motion"][1]["params"]["scale_m"] = 20.0 + 0.01 * k
        return Project.model_validate(doc)

    t = interleaved(
        {
            "ours": lambda: warm.compile(edited(), audio),
            "reference": lambda: Compiler().compile(edited(), audio, incremental=False),
        }
    )
    return report_pair("compile_one_motion_edit_in_process_24v", t["ours"], t["reference"], COMMAND)


def run() -> list[dict[str, object]]:
    return [full(24, 1.0), full(200, 10.0), edit_in_process(), edit_through_rest()]


if __name__ == "__main__":
    run()
