"""Command round trip, REST → vessel ack, on loopback: the operator service and one SITL vessel agent.

Both are the shipped programs (``python -m wow_operator`` and ``wow-vessel run --backend sitl --lte off``) on
the machine's Mosquitto and Redis. A command alternates lights_off / lights_on, so every one is accepted and
acked. Ours answers the POST when the ack arrives (``?wait_s=``, woken by the ack itself); the
straightforward reference POSTs and then polls GET /v1/commands/{nonce} every 10 ms until an ack is there.
"""

from __future__ import annotations

import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx
import numpy as np
from wow_cli.stack.ports import free_port
from wow_kit.settings import DEV_SIGNING_KEY
from wow_proto.commands import LightsOffArgs, LightsOnArgs
from wow_proto.operator import CommandReport, CommandRequest

from bench.common import REPEAT, private_broker, report
from bench.ingest import TOKEN, _mqtt, _ready, _serve, _stop

VESSEL = "bench-01"
AUTH = {"Authorization": f"Bearer {TOKEN}", "Content-Type": "application/json"}


def _request(k: int) -> bytes:
    args = LightsOffArgs() if k % 2 == 0 else LightsOnArgs()
    return CommandRequest(vessel_id=VESSEL, args=args).to_json_bytes()


def _pause(rng: random.Random) -> None:
    """An operator is not in step with the boat's loop: a random pause between commands."""
    time.sleep(rng.uniform(0.0, 0.05))


def ours(client: httpx.Client, url: str, n: int) -> list[float]:
    out, rng = [], random.Random(1)
    for k in range(n):
        _pause(rng)
        t0 = time.perf_counter()
        resp = client.post(f"{url}/v1/commands", params={"wait_s": 2.0}, content=_request(k), headers=AUTH)
        record = CommandReport.model_validate_json(resp.content)
        if record.acks:
            out.append(time.perf_counter() - t0)
    return out


def reference(client: httpx.Client, url: str, n: int) -> list[float]:
    out, rng = [], random.Random(2)
    for k in range(n):
        _pause(rng)
        t0 = time.perf_counter()
        resp = client.post(f"{url}/v1/commands", content=_request(k), headers=AUTH)
        nonce = CommandReport.model_validate_json(resp.content).command.nonce
        while time.perf_counter() - t0 < 2.0:
            got = client.get(f"{url}/v1/commands/{nonce}", headers=AUTH)
            record = CommandReport.model_validate_json(got.content)
            if record.acks:
                out.append(time.perf_counter() - t0)
                break
            time.sleep(0.01)
    return out


def _agent(data: Path) -> subprocess.Popen[bytes]:
    env = os.environ | {"WOW_FLEET_KEY": DEV_SIGNING_KEY, "WOW_VESSEL_SHOW_DIR": str(data / "shows")}
    argv = [sys.executable, "-m", "wow_vessel.cli", "run", "--backend", "sitl", "--lte", "off"]
    argv += ["--id", VESSEL, "--broker", _mqtt(), "--scenario", "calm"]
    log = (data / "agent.log").open("wb")
    return subprocess.Popen(argv, env=env, stdout=log, stderr=log)


def run() -> None:
    with private_broker() as url:
        os.environ["WOW_BENCH_MQTT"] = url
        _run()


def _run() -> None:
    n = int(os.environ.get("WOW_BENCH_COMMANDS", "300"))
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp)
        port = free_port()
        procs = [_serve("wow_operator", f"bench-op-{port}", port, data), _agent(data)]
        url = f"http://127.0.0.1:{port}"
        try:
            _ready(procs[0], "wow_operator", port, data)
            time.sleep(3.0)  # the agent connects and subscribes
            with httpx.Client(timeout=10) as client:
                ours(client, url, 20)  # the same warm-up for both paths
                reference(client, url, 20)
                ref: list[float] = []
                mine: list[float] = []
                for _ in range(REPEAT):  # interleaved rounds: drift on the machine hits both
                    ref += reference(client, url, n // REPEAT)
                    mine += ours(client, url, n // REPEAT)
        finally:
            _stop(procs)
    p99 = float(np.percentile(mine, 99))
    report(
        "command round trip REST → vessel ack (p99)",
        p99,
        float(np.percentile(ref, 99)),
        ours_p50_ms=round(float(np.percentile(mine, 50)) * 1e3, 1),
        ours_p99_ms=round(p99 * 1e3, 1),
        reference_p50_ms=round(float(np.percentile(ref, 50)) * 1e3, 1),
        reference_p99_ms=round(float(np.percentile(ref, 99)) * 1e3, 1),
        acked=f"{len(mine)}/{n} ours, {len(ref)}/{n} reference",
    )


if __name__ == "__main__":
    run()
