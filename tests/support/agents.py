"""Real SITL vessel agent processes for tests, configured the way `wow up` configures them."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from wow_cli.stack.plan import write_vessel_files

from tests.support.brokers import PASSWORD, PrivateMosquitto


class Agent:
    """One real agent process (`wow-vessel run`), as `wow up` starts it."""

    def __init__(self, home: Path, broker: PrivateMosquitto, vessel_id: str, fleet_key: str) -> None:
        self.config = write_vessel_files(
            home, vessel_id, broker.url(listener="fleet"), PASSWORD, fleet_key, "calm"
        )
        self.log = home / "agent.log"
        self.proc: subprocess.Popen[bytes] | None = None

    def start(self) -> None:
        with self.log.open("ab") as out:
            argv = [sys.executable, "-m", "wow_vessel.cli", "run", "--config", str(self.config)]
            self.proc = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT)

    def kill(self) -> None:
        assert self.proc is not None
        self.proc.kill()
        self.proc.wait(10)

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.kill()
