"""CPU-heavy request work, off the event loop and behind everything else.

A handler that computes for a second must not stall /healthz, commands or the broker's client, and on a
small machine it must not starve what runs beside it (a SITL fleet, the broker). Its work runs at the lowest
scheduling priority (Linux's SCHED_IDLE, or nice), in one of two places:
- `run_heavy`: a small pool of threads, for work that is mostly numpy and scipy, which release the GIL;
- `run_apart`: one worker process, for work whose Python is as heavy as its numpy (parsing a large body,
  building thousands of models). In a thread that part holds the GIL, a SCHED_IDLE holder the kernel
  preempts stalls the event loop behind it (a priority inversion), and the garbage its models leave makes
  the service's own collector pause the loop. A process shares neither.
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import importlib
import logging
import multiprocessing
import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor, ThreadPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import ParamSpec, TypeVar

from wow_kit.problems import ProblemError

log = logging.getLogger(__name__)
P = ParamSpec("P")
T = TypeVar("T")
NICE = 10
"""How much the heavy threads lower their priority [nice steps]."""
POLICY_ENV = "WOW_HEAVY_SCHED"
"""`idle` (the default) or `nice`. On a machine that also runs niced batch work (a CI runner, whose other
tests run at nice 10 beside a live stack's), SCHED_IDLE work gets almost no CPU and the stack's SITL
validation or assignment waits on the batch; `nice` puts the heavy work on equal terms with it."""


def _lower_priority() -> None:
    """SCHED_IDLE where Linux has it: the thread runs only on a core nothing else wants, so a busy small
    machine (a SITL fleet, the broker) never waits on it; otherwise, or with WOW_HEAVY_SCHED=nice, nice.
    Either needs no privilege."""
    tid = threading.get_native_id()
    with contextlib.suppress(OSError, AttributeError):
        if os.environ.get(POLICY_ENV, "idle") != "nice":
            os.sched_setscheduler(tid, os.SCHED_IDLE, os.sched_param(0))
            return
    with contextlib.suppress(OSError, AttributeError):  # not Linux, or not allowed: run at normal priority
        os.setpriority(os.PRIO_PROCESS, tid, NICE)


@functools.cache
def _pool() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=2, thread_name_prefix="heavy", initializer=_lower_priority)


async def run_heavy(fn: Callable[P, T], *args: P.args, **kwargs: P.kwargs) -> T:
    """fn(*args, **kwargs) on a low-priority worker thread; the caller's event loop stays free."""
    loop = asyncio.get_running_loop()
    return await loop.run_in_executor(_pool(), functools.partial(fn, *args, **kwargs))


_PRELOAD: list[str] = []
"""What a new worker process imports before it lowers its priority (`warm_apart`)."""


@functools.cache
def _apart() -> ProcessPoolExecutor:
    # spawn, not fork: the service has threads (the broker's client, uvicorn's), and a forked child inherits
    # their locks held. One worker: the machine is small, and requests that big are rare.
    spawn = multiprocessing.get_context("spawn")
    return ProcessPoolExecutor(
        max_workers=1, mp_context=spawn, initializer=_start_worker, initargs=(tuple(_PRELOAD),)
    )


def _start_worker(modules: tuple[str, ...]) -> None:
    threading.Thread(target=_leave_with, args=(os.getppid(),), daemon=True, name="parent-watch").start()
    # The imports run at normal priority: they are seconds of work once, and starved behind a busy machine
    # they would keep the service unready (see warm_apart) for as long as it stays busy.
    for module in modules:
        # One that fails to import fails its own warm-up and the requests that need it, not the worker.
        with contextlib.suppress(ImportError):
            importlib.import_module(module)
    _lower_priority()


def _leave_with(parent: int) -> None:
    # A service stopped by a signal ends without its exit hooks (uvicorn re-raises the signal it caught), so
    # nothing tells its worker to go: the worker leaves once it finds itself orphaned, or it would hold its
    # hundred megabytes for good after every restart.
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(0)


def _import(module: str) -> None:
    importlib.import_module(module)


def preload_apart(module: str) -> None:
    """Have the worker process import `module` at normal priority whenever it starts, without starting it
    now: for work rare enough that a warm worker's hundred megabytes are not worth holding. Call it before
    the first `run_apart`."""
    if module not in _PRELOAD:
        _PRELOAD.append(module)


def warm_apart(module: str) -> Future[None]:
    """Start the worker process now, importing `module`, without waiting; the future says when it is up. The
    first request must not wait for an interpreter and its imports (seconds: scipy alone takes over one)."""
    preload_apart(module)
    return _apart().submit(_import, module)


async def run_apart(fn: Callable[..., T], *args: object) -> T:
    """fn(*args) in the low-priority worker process; fn, its arguments and its result must pickle (fn by
    name: a module-level function). A worker that died (killed for memory, say) is replaced, and the
    request that lost it answered 503."""
    loop = asyncio.get_running_loop()
    pool = _apart()
    try:
        return await loop.run_in_executor(pool, fn, *args)
    except BrokenProcessPool as exc:
        log.error("the worker process died; starting a new one for the next request")
        with contextlib.suppress(Exception):
            _apart.cache_clear()
            pool.shutdown(wait=False, cancel_futures=True)
        raise ProblemError(
            503, "Worker lost", "the process computing this died; try again", headers={"Retry-After": "2"}
        ) from exc
