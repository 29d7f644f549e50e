"""CPU-heavy request work, off the event loop and behind everything else.

A handler that computes for a second must not stall /healthz, commands or the broker's client, and on a
small machine it must not starve what runs beside it (a SITL fleet, the broker). Its work goes to a small
pool of threads that lower their own scheduling priority (Linux's SCHED_IDLE, or nice, applies per
thread), and numpy and scipy release the GIL while they compute, so the event loop keeps answering.
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import ParamSpec, TypeVar

P = ParamSpec("P")
T = TypeVar("T")
NICE = 10
"""How much the heavy threads lower their priority [nice steps]."""


def _lower_priority() -> None:
    """SCHED_IDLE where Linux has it: the thread runs only on a core nothing else wants, so a busy small
    machine (a SITL fleet, the broker) never waits on it; otherwise nice. Either needs no privilege."""
    tid = threading.get_native_id()
    with contextlib.suppress(OSError, AttributeError):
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
