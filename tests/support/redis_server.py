"""A private Redis on a free port, configured exactly as `wow up` runs it (AOF), for tests that restart it."""

from __future__ import annotations

import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from wow_cli.stack.ports import free_port
from wow_cli.stack.servers import ServerPlan, plan_redis


@dataclass
class PrivateRedis:
    plan: ServerPlan
    proc: subprocess.Popen[bytes]

    @property
    def url(self) -> str:
        return self.plan.url

    def stop(self) -> None:
        self.proc.terminate()  # a clean shutdown, as a service manager does it
        self.proc.wait(10)

    def restart(self) -> None:
        self.stop()
        self.proc = _spawn(self.plan)


def _spawn(plan: ServerPlan) -> subprocess.Popen[bytes]:
    proc = subprocess.Popen(plan.spec.argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 10
    while plan.spec.ready() is not None:
        if time.monotonic() > deadline:
            proc.kill()
            raise RuntimeError("redis did not start")
        time.sleep(0.05)
    return proc


def start_private_redis(workdir: Path) -> PrivateRedis:
    plan = plan_redis(workdir, free_port())
    return PrivateRedis(plan, _spawn(plan))
