"""Heavy work off the event loop: the worker process runs at the lowest priority, in a process of its own,
and one that dies costs its request a 503, not the service its worker."""

from __future__ import annotations

import asyncio
import contextlib
import os
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest
from fastapi import APIRouter, FastAPI, Request, Response
from fastapi.testclient import TestClient
from pydantic import BaseModel
from wow_kit import heavy
from wow_kit.apart import MAX_WAITING, answer_apart, warm_hook
from wow_kit.app import create_service_app
from wow_kit.heavy import preload_apart, run_apart, run_heavy
from wow_kit.problems import ProblemError, install_problem_handlers
from wow_planner.settings import PlannerSettings


def test_apart_work_runs_in_another_process_at_idle_priority() -> None:
    async def go() -> tuple[int, int]:
        return await run_apart(os.getpid), await run_apart(os.sched_getscheduler, 0)

    pid, policy = asyncio.run(go())
    assert pid != os.getpid() and policy == os.SCHED_IDLE


def test_a_dead_worker_answers_503_and_the_next_request_gets_a_new_one() -> None:
    async def go() -> tuple[int, int]:
        first = await run_apart(os.getpid)
        with pytest.raises(ProblemError) as lost:
            await run_apart(os._exit, 3)
        assert lost.value.status == 503 and lost.value.headers["Retry-After"]
        return first, await run_apart(os.getpid)

    first, second = asyncio.run(go())
    assert first != second != os.getpid()


def _imported(module: str) -> bool:
    return module in sys.modules


def test_a_preloaded_module_is_imported_by_every_new_worker_before_its_first_task() -> None:
    async def go() -> bool:
        with contextlib.suppress(ProblemError):
            await run_apart(os._exit, 3)  # whatever worker ran before: the next one is new
        return await run_apart(_imported, "tabnanny")

    preload_apart("tabnanny")  # nothing else imports it
    try:
        assert "tabnanny" not in sys.modules and asyncio.run(go())
    finally:
        heavy._PRELOAD.remove("tabnanny")


def test_heavy_threads_run_at_idle_priority() -> None:
    assert asyncio.run(run_heavy(os.sched_getscheduler, 0)) == os.SCHED_IDLE


def test_readyz_waits_for_the_worker_a_service_warms(redis_url: str, mqtt_url: str) -> None:
    settings = PlannerSettings(dev_mode=True, redis_url=redis_url, mqtt_url=mqtt_url)
    hooks = [warm_hook("wow_operator.assign"), warm_hook("no_such.module")]
    with TestClient(create_service_app(settings, hooks=hooks)) as client:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            checks = client.get("/readyz").json()["checks"]
            if not any((c["detail"] or "").endswith("starting") for c in checks.values()):
                break
            time.sleep(0.1)
        assert checks["worker (wow_operator.assign)"] == {"ok": True, "detail": None}
        assert "No module named 'no_such'" in checks["worker (no_such.module)"]["detail"]
        assert client.get("/readyz").status_code == 503
        assert asyncio.run(run_apart(os.getpid)) != os.getpid()  # the worker still works


class Nap(BaseModel):
    s: float


def nap(body: Nap) -> Nap:
    time.sleep(body.s)
    return body


def test_a_route_answered_apart_turns_away_what_would_queue_past_its_bound() -> None:
    router = APIRouter()

    @router.post("/nap")
    async def route(request: Request) -> Response:
        return await answer_apart(request, Nap, nap)

    app = FastAPI()
    app.include_router(router)
    install_problem_handlers(app)

    async def go() -> list[int]:
        await run_apart(os.getpid)  # the worker is up: the naps, not its start, fill the queue
        transport = httpx.ASGITransport(app=app)
        async with httpx.AsyncClient(transport=transport, base_url="http://t") as client:
            sent = [client.post("/nap", json={"s": 0.5}) for _ in range(MAX_WAITING + 3)]
            return [r.status_code for r in await asyncio.gather(*sent)]

    codes = asyncio.run(go())
    assert sorted(codes) == [200] * MAX_WAITING + [503] * 3
    assert asyncio.run(run_apart(os.getpid)) != os.getpid()  # and the queue drained


def test_the_worker_leaves_when_its_service_is_killed() -> None:
    script = (
        "import asyncio, os, signal\n"
        "from wow_kit.heavy import run_apart\n"
        "print(asyncio.run(run_apart(os.getpid)), flush=True)\n"
        "os.kill(os.getpid(), signal.SIGKILL)\n"
    )
    argv = [sys.executable, "-c", script]
    done = subprocess.run(argv, check=False, capture_output=True, text=True, timeout=60)
    worker = int(done.stdout.split()[0])
    deadline = time.monotonic() + 10
    while _alive(worker) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _alive(worker)


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"  # a zombie has left; reaping it is its new parent's business


def test_the_suite_names_the_heavy_policy_variable_the_services_read() -> None:
    """tests/conftest.py spells it out (it imports no service); this keeps the two spellings one."""
    from tests.conftest import HEAVY_POLICY_ENV

    assert HEAVY_POLICY_ENV == heavy.POLICY_ENV
