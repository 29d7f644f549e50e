"""What a fleet-sized assignment costs the requests beside it: /healthz round trips while 2000 × 2000 CAPT
assignments run back to back, on one uvicorn process serving two routes to the same `assign`.

- Reference: the route a FastAPI user writes from its docs, a plain `def` taking the parsed `AssignRequest`
  and returning the `Assignment` (FastAPI parses and validates the body and encodes the answer on the event
  loop, and runs the function in its thread pool).
- Ours: the operator's route (`wow_kit.apart.answer_apart`): the raw body to a SCHED_IDLE worker process,
  which parses, solves and serialises.

Each round runs a burst of three assignments per side, in turn, with /healthz probed every 5 ms throughout;
the figure is the worst and the 99th-percentile loaded round trip, beside the idle one and the time an
assignment takes.
"""

from __future__ import annotations

import contextlib
import os
import random
import subprocess
import sys
import threading
import time
from collections.abc import AsyncIterator
from pathlib import Path

import httpx
import numpy as np
from fastapi import FastAPI, Request, Response
from wow_cli.stack.ports import free_port
from wow_kit.apart import answer_apart
from wow_kit.heavy import warm_apart
from wow_operator.assign import assign
from wow_proto.operator import Assignment, AssignRequest

from bench.common import REPEAT, report
from tests.support.serving import wait_until_ready

N = 2000
BURST = 3


@contextlib.asynccontextmanager
async def _lifespan(_app: FastAPI) -> AsyncIterator[None]:
    warm_apart("wow_operator.assign").result(timeout=60)  # as the operator does, before it is ready
    yield


app = FastAPI(lifespan=_lifespan)


@app.get("/healthz")
async def healthz() -> dict[str, str]:
    return {"status": "ok"}


@app.post("/reference/assign", response_model=Assignment)
def reference_assign(req: AssignRequest) -> Assignment:
    return assign(req)


@app.post("/ours/assign", response_model=Assignment)
async def ours_assign(request: Request) -> Response:
    return await answer_apart(request, AssignRequest, assign)


def _body() -> bytes:
    rng = random.Random(3)

    def spots(prefix: str) -> list[dict[str, object]]:
        return [
            {"id": f"{prefix}{i}", "x_m": rng.uniform(-500, 500), "y_m": rng.uniform(-500, 500)}
            for i in range(N)
        ]

    req = AssignRequest.model_validate(
        {"vessels": spots("v"), "slots": spots("s"), "method": "capt", "tolerance_m": 2000.0}
    )
    return req.model_dump_json().encode()


def _probe(url: str, until: threading.Event) -> list[float]:
    out = []
    with httpx.Client(timeout=30) as client:
        while not until.is_set():
            t0 = time.perf_counter()
            client.get(f"{url}/healthz")
            out.append(time.perf_counter() - t0)
            time.sleep(0.005)
    return out


def _burst(url: str, side: str, body: bytes) -> tuple[list[float], list[float]]:
    """BURST assignments on `side`, /healthz probed meanwhile: (probe round trips, assignment times) [s]."""
    done = threading.Event()
    probes: list[float] = []
    prober = threading.Thread(target=lambda: probes.extend(_probe(url, done)))
    prober.start()
    took = []
    with httpx.Client(timeout=300) as client:
        for _ in range(BURST):
            t0 = time.perf_counter()
            resp = client.post(
                f"{url}/{side}/assign", content=body, headers={"content-type": "application/json"}
            )
            took.append(time.perf_counter() - t0)
            if resp.status_code != 200 or len(Assignment.model_validate_json(resp.content).pairs) != N:
                raise RuntimeError(f"{side}: {resp.status_code} {resp.text[:200]}")
    done.set()
    prober.join()
    return probes, took


def run() -> None:
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    root = Path(__file__).resolve().parents[1]
    argv = [
        sys.executable,
        "-m",
        "uvicorn",
        "bench.assign_stall:app",
        "--port",
        str(port),
        "--log-level",
        "warning",
    ]
    proc = subprocess.Popen(argv, cwd=root, env=os.environ | {"PYTHONPATH": str(root)})
    try:
        wait_until_ready(url, proc, path="/healthz")
        body = _body()
        idle_done = threading.Event()
        timer = threading.Timer(3.0, idle_done.set)
        timer.start()
        idle = _probe(url, idle_done)
        for side in ("reference", "ours"):  # the same warm-up for both
            _burst(url, side, body)
        probes: dict[str, list[float]] = {"reference": [], "ours": []}
        took: dict[str, list[float]] = {"reference": [], "ours": []}
        for _ in range(REPEAT):  # interleaved rounds: drift on the machine hits both
            for side in ("reference", "ours"):
                p, t = _burst(url, side, body)
                probes[side] += p
                took[side] += t
    finally:
        proc.terminate()
        proc.wait(20)
    _report(idle, probes, took)


def _report(idle: list[float], probes: dict[str, list[float]], took: dict[str, list[float]]) -> None:
    def ms(xs: list[float], q: float) -> float:
        return round(float(np.percentile(xs, q)) * 1e3, 1)

    ours, ref = probes["ours"], probes["reference"]
    report(
        f"/healthz beside {N} × {N} CAPT assignments (worst round trip)",
        max(ours),
        max(ref),
        ours_worst_ms=round(max(ours) * 1e3, 1),
        ours_p99_ms=ms(ours, 99),
        reference_worst_ms=round(max(ref) * 1e3, 1),
        reference_p99_ms=ms(ref, 99),
        idle_worst_ms=round(max(idle) * 1e3, 1),
        idle_p99_ms=ms(idle, 99),
        probes=f"{len(ours)} ours, {len(ref)} reference, {len(idle)} idle",
    )
    report(
        f"{N} × {N} CAPT assignment, request to answer (median)",
        float(np.median(took["ours"])),
        float(np.median(took["reference"])),
        assignments=f"{len(took['ours'])} per side",
    )


if __name__ == "__main__":
    run()
