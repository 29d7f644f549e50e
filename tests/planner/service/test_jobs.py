"""Two planner workers share the compile queue in a real Redis; one is killed mid-job and nothing is lost."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from wow_cli.stack.ports import free_port

from tests.support.projects import clip, project
from tests.support.serving import wait_until_ready

pytestmark = pytest.mark.integration
TOKEN = {"Authorization": "Bearer test-token-123"}


def _worker(
    tmp_path: Path, redis_url: str, unique: str, name: str, service: str = "planner", **extra: str
) -> tuple[subprocess.Popen[bytes], str]:
    """A service process of its own (log file closed once the process has its copy)."""
    port = free_port()
    p = f"WOW_{service.upper()}_"
    env = os.environ | {
        p + "DEV_MODE": "true",
        p + "API_TOKEN": "test-token-123",
        p + "REDIS_URL": redis_url,
        p + "REDIS_PREFIX": f"wowtest-{unique}",
        p + "MQTT_URL": "",
        p + "PORT": str(port),
        p + "DATA_DIR": str(tmp_path / name),
        p + "CLAIM_IDLE_S": "2",
        **{p + k: v for k, v in extra.items()},
    }
    with open(tmp_path / f"{name}.log", "wb") as log:
        proc = subprocess.Popen([sys.executable, "-m", f"wow_{service}"], env=env, stdout=log, stderr=log)
    url = f"http://127.0.0.1:{port}"
    try:
        wait_until_ready(url, proc, tmp_path / f"{name}.log")
    except AssertionError:
        proc.kill()
        raise
    return proc, url


@pytest.fixture
def workers(
    tmp_path: Path, redis_url: str, unique: str
) -> Iterator[list[tuple[subprocess.Popen[bytes], str]]]:
    procs = [_worker(tmp_path, redis_url, unique, n) for n in ("a", "b")]
    try:
        yield procs
    finally:
        for p, _ in procs:
            if p.poll() is None:
                p.terminate()
                p.wait(10)


def _heavy() -> dict[str, Any]:
    """Big enough to take a couple of seconds, so a worker can be killed in the middle of it."""
    light = [clip(f"l{k}", 0, 300, {"effect": {"kind": "sparkle", "seed": k}}, layer=k % 8) for k in range(6)]
    ring = [clip("ring", 0, 300, {"shape": {"kind": "circle"}, "scale_m": 90.0})]
    return {"project": project(150, 300.0, motion=ring, light=light).model_dump(mode="json")}


def _status(url: str, job_id: str) -> dict[str, Any]:
    return dict(httpx.get(f"{url}/v1/jobs/{job_id}", timeout=5, headers=TOKEN).json())


def test_two_workers_share_jobs_and_a_killed_worker_loses_none(
    workers: list[tuple[subprocess.Popen[bytes], str]],
) -> None:
    (a, url_a), (b, url_b) = workers
    body = _heavy()
    jobs = [
        httpx.post(f"{url_a}/v1/compile", json=body, headers=TOKEN, timeout=30).json()["job_id"]
        for _ in range(3)
    ]
    # Wait until a worker is compiling, then SIGKILL that very process in the middle of the job.
    by_pid = {a.pid: (a, url_b), b.pid: (b, url_a)}
    deadline = time.monotonic() + 60
    victim: tuple[subprocess.Popen[bytes], str] | None = None
    while victim is None and time.monotonic() < deadline:
        for job_id in jobs:
            st = _status(url_a, job_id)
            if st["state"] == "running" and "compiling on" in (st["message"] or ""):
                victim = by_pid[int(st["message"].split("-")[-2])]
                break
        time.sleep(0.02)
    assert victim is not None, "no worker ever ran a job"
    proc, survivor = victim
    proc.send_signal(signal.SIGKILL)
    proc.wait(5)
    deadline = time.monotonic() + 120
    states: dict[str, str] = {}
    while time.monotonic() < deadline:
        states = {j: _status(survivor, j)["state"] for j in jobs}
        if all(s in ("done", "failed") for s in states.values()):
            break
        time.sleep(0.2)
    assert set(states.values()) == {"done"}, states
    results = [httpx.get(f"{survivor}/v1/jobs/{j}/result", timeout=5, headers=TOKEN).json() for j in jobs]
    hashes = {r["content_hash"] for r in results}
    assert len(hashes) == 1  # the same document compiles to the same show, whoever compiled it


def test_compile_by_project_id_reads_the_show_store_and_stores_the_show_back(
    tmp_path: Path, redis_url: str, unique: str
) -> None:
    store, store_url = _worker(tmp_path, redis_url, unique, "store", service="showstore")
    planner, url = _worker(tmp_path, redis_url, unique, "p", SHOWSTORE_URL=store_url)
    try:
        doc = project(3, 10.0).model_dump(mode="json")
        assert httpx.post(f"{store_url}/v1/projects", json=doc, headers=TOKEN).status_code == 201
        job = httpx.post(f"{url}/v1/compile", json={"project_id": doc["id"]}, headers=TOKEN).json()["job_id"]
        deadline = time.monotonic() + 60
        while _status(url, job)["state"] not in ("done", "failed") and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _status(url, job)["state"] == "done"
        outcome = httpx.get(f"{url}/v1/jobs/{job}/result", timeout=5, headers=TOKEN).json()
        assert outcome["stored_revision"] == 1
        stored = httpx.get(f"{store_url}/v1/shows/{outcome['content_hash']}", timeout=5, headers=TOKEN).json()
        assert stored["project_id"] == doc["id"] and stored["project_revision"] == 1
        assert stored["report"]["ok"] == outcome["report"]["ok"]
        missing = httpx.post(
            f"{url}/v1/compile", json={"project_id": "00000000-0000-4000-8000-0000000000aa"}, headers=TOKEN
        )
        assert missing.status_code == 404
    finally:
        for proc in (store, planner):
            proc.terminate()
            proc.wait(10)
