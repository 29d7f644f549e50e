"""Start a private Mosquitto with the project's real config: two listeners, their ACLs and users."""

from __future__ import annotations

import signal
import socket
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from wow_cli.stack.acl import SHORE_USERS
from wow_cli.stack.ports import free_port
from wow_cli.stack.servers import broker_home, write_broker_dir

PASSWORD = "test-password"


@dataclass
class PrivateMosquitto:
    port: int
    """The shore listener."""
    proc: subprocess.Popen[bytes]
    workdir: Path
    fleet_port: int = 0
    """The vessels' listener."""

    def url(self, user: str | None = None, *, listener: str | None = None) -> str:
        """user's URL on its own listener (shore users on shore, everyone else on fleet), or the one named."""
        auth = f"{user}:{PASSWORD}@" if user else ""
        where = listener or ("shore" if user is None or user in SHORE_USERS else "fleet")
        return f"mqtt://{auth}127.0.0.1:{self.port if where == 'shore' else self.fleet_port}"

    def stop(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(5)

    def restart(self) -> None:
        self.stop()
        self.proc = _spawn(self.workdir)
        _wait_listening(self.port)
        _wait_listening(self.fleet_port)

    def freeze(self) -> None:
        """SIGSTOP: the broker holds its connections but answers nothing (a hung broker)."""
        self.proc.send_signal(signal.SIGSTOP)

    def thaw(self) -> None:
        self.proc.send_signal(signal.SIGCONT)


def _spawn(workdir: Path) -> subprocess.Popen[bytes]:
    with open(workdir / "broker.log", "ab") as log:
        return subprocess.Popen(["mosquitto", "-c", str(workdir / "mosquitto.conf")], stdout=log, stderr=log)


def _wait_listening(port: int, timeout_s: float = 10.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.2):
                return
        except OSError:
            time.sleep(0.05)
    raise RuntimeError(f"mosquitto did not listen on {port}")


def start_private_mosquitto(
    workdir: Path, vessel_ids: tuple[str, ...] = ("vessel-01", "vessel-02")
) -> PrivateMosquitto:
    """Every user's password is PASSWORD (tests address users by name; the per-vessel passwords of a real
    stack are tested with `wow up`)."""
    home = broker_home(workdir)
    port, fleet_port = free_port(), free_port()
    write_broker_dir(
        home,
        shore=dict.fromkeys(SHORE_USERS, PASSWORD),
        vessels=dict.fromkeys(vessel_ids, PASSWORD),
        shore_port=port,
        fleet_port=fleet_port,
        persistence=False,
    )
    proc = _spawn(home)
    _wait_listening(port)
    _wait_listening(fleet_port)
    return PrivateMosquitto(port, proc, home, fleet_port)
