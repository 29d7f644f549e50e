"""Start a private Mosquitto with the project's real ACL and users."""

from __future__ import annotations

import socket
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from wow_cli.stack.acl import OPERATOR_USER, SHORE_USER, render_mosquitto_conf
from wow_cli.stack.ports import free_port
from wow_cli.stack.servers import write_mosquitto_passwd

REPO = Path(__file__).resolve().parents[2]
DEPLOY_ACL = REPO / "deploy" / "mosquitto" / "acl"
PASSWORD = "test-password"


@dataclass
class PrivateMosquitto:
    port: int
    proc: subprocess.Popen[bytes]
    workdir: Path

    def url(self, user: str | None = None) -> str:
        auth = f"{user}:{PASSWORD}@" if user else ""
        return f"mqtt://{auth}127.0.0.1:{self.port}"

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
    workdir.mkdir(parents=True, exist_ok=True)
    users = {SHORE_USER: PASSWORD, OPERATOR_USER: PASSWORD, **dict.fromkeys(vessel_ids, PASSWORD)}
    write_mosquitto_passwd(workdir / "passwd", users)
    port = free_port()
    conf = render_mosquitto_conf(
        port=port,
        bind="127.0.0.1",
        password_file=str(workdir / "passwd"),
        acl_file=str(DEPLOY_ACL),
        persistence_dir=None,
        log_file=None,
    )
    import getpass
    import os

    if os.geteuid() == 0:
        conf += f"user {getpass.getuser()}\n"
    (workdir / "mosquitto.conf").write_text(conf)
    proc = _spawn(workdir)
    _wait_listening(port)
    return PrivateMosquitto(port, proc, workdir)
