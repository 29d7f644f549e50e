"""`wow up` starts the whole stack, every /readyz answers, and Ctrl-C stops it with no orphans."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from wow_cli.stack.ports import free_port
from wow_cli.stack.services import SERVICES

pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.realtime]


def _get(url: str) -> tuple[int, dict[str, object]]:
    with urllib.request.urlopen(url, timeout=5) as resp:  # noqa: S310 - loopback URL built here
        return resp.status, json.loads(resp.read())


def _descendants(pid: int) -> set[int]:
    kids: set[int] = set()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == pid:
            child = int(entry.name)
            kids |= {child} | _descendants(child)
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _vessels_online(data_dir: Path, count: int, timeout_s: float = 30.0) -> set[str]:
    """Vessel ids whose retained status says online, read with the operator's credentials."""
    from wow_proto.telemetry import VesselStatus

    from tests.support.mqtt import TestClient as MqttClient

    creds = json.loads((data_dir / "credentials.json").read_text())
    shore = json.loads((data_dir / "stack.json").read_text())["urls"]["mqtt"].split("://", 1)[1]
    client = MqttClient(f"mqtt://operator:{creds['operator_password']}@{shore}")
    online: set[str] = set()
    try:
        client.subscribe("wow/v1/vessels/+/status")
        deadline = time.monotonic() + timeout_s
        while len(online) < count and time.monotonic() < deadline:
            if client.messages.empty():
                time.sleep(0.2)
                continue
            status = VesselStatus.model_validate_json(client.expect(1.0).payload)
            if status.availability == "online":
                online.add(status.vessel_id)
    finally:
        client.close()
    return online


def test_wow_up_serves_every_readyz_and_stops_cleanly(tmp_path: Path) -> None:
    port = free_port()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "wow_cli",
            "up",
            "--data-dir",
            str(tmp_path),
            "--port",
            str(port),
            "--vessels",
            "2",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env={**os.environ, "COLUMNS": "200"},
    )
    assert proc.stdout is not None
    started = time.monotonic()
    try:
        line = proc.stdout.readline().decode()
        elapsed = time.monotonic() - started
        assert line.startswith("WOW_READY"), proc.stderr.read().decode() if proc.stderr else ""
        # A cold start of every service on 2 shared cores: about 17 s on a quiet machine, 52 s on a CI
        # machine running at a third of its pace; a stack that hangs on a timeout takes far longer.
        assert elapsed < 90, f"stack took {elapsed:.1f} s"
        children = _descendants(proc.pid)
        assert len(children) >= len(SERVICES) + 5  # services, gateway, broker, redis, two vessels
        for svc in SERVICES:
            status, body = _get(f"http://127.0.0.1:{port}/api/{svc.name}/readyz")
            assert status == 200
            assert body["ready"] is True
            assert body["service"] == svc.name
        status, body = _get(f"http://127.0.0.1:{port}/readyz")
        assert body["service"] == "gateway"
        assert _vessels_online(tmp_path, 2) == {"vessel-01", "vessel-02"}  # the SITL fleet joined the broker
        _assert_secrets_stay_secret(tmp_path, children)
        _assert_a_restart_refuses_no_one(tmp_path, children)
    finally:
        # Ctrl-C, and at once the SIGTERM a wrapper (make, timeout) forwards: one clean stop, no traceback.
        proc.send_signal(signal.SIGINT)
        proc.send_signal(signal.SIGTERM)
        code = proc.wait(30)
        if proc.stdout:
            proc.stdout.close()
        err = proc.stderr.read().decode() if proc.stderr else ""
        if proc.stderr:
            proc.stderr.close()
    assert code == 0, err
    assert "stopped." in err and "Traceback" not in err, err
    assert "API token" in err
    time.sleep(0.5)
    orphans = [pid for pid in children if _alive(pid)]
    assert not orphans, f"left behind: {orphans}"


def _assert_a_restart_refuses_no_one(data_dir: Path, children: set[int]) -> None:
    """kill -9 of a service: `wow up` holds its listening socket, so a request sent while it is dead waits
    for the restarted one instead of being refused."""
    url = json.loads((data_dir / "stack.json").read_text())["urls"]["showstore"]
    victim = next(pid for pid in children if "-m wow_showstore" in _cmdline(pid))
    os.kill(victim, signal.SIGKILL)
    while _alive(victim):
        time.sleep(0.01)
    with urllib.request.urlopen(f"{url}/healthz", timeout=120) as resp:  # noqa: S310 - loopback URL
        assert resp.status == 200


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def _uid(pid: int) -> int | None:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    return int(next(line.split()[1] for line in status.splitlines() if line.startswith("Uid:")))


def _assert_secrets_stay_secret(data_dir: Path, children: set[int]) -> None:
    """The findings: one shared vessel password, secrets on command lines and in 0644 logs, a password-less
    Redis and a root broker."""
    creds = json.loads((data_dir / "credentials.json").read_text())
    passwords = creds["vessel_passwords"]
    assert set(passwords) == {"vessel-01", "vessel-02"} and len(set(passwords.values())) == 2
    secrets = [*passwords.values(), creds["signing_key"], creds["redis_password"], creds["shore_password"]]
    for pid in children:
        line = _cmdline(pid)
        assert not any(s in line for s in secrets), f"a secret on the command line of {pid}: {line[:80]}"
        if line.startswith("/usr/sbin/mosquitto") or "mosquitto -c" in line:
            assert _uid(pid) != 0, "the broker runs as root"
    for path in [data_dir / "credentials.json", *(data_dir / "logs").iterdir()]:
        assert path.stat().st_mode & 0o077 == 0, f"{path} is readable by others"
    for path in (data_dir / "logs").iterdir():
        assert not any(s in path.read_text(errors="replace") for s in secrets), f"a secret in {path}"
    for vid in passwords:
        for name in ("mqtt-password", "fleet-key"):
            assert (data_dir / "vessels" / vid / name).stat().st_mode & 0o777 == 0o600
    redis_url = json.loads((data_dir / "stack.json").read_text())["urls"]["redis"]
    assert creds["redis_password"] not in redis_url
    import redis

    with pytest.raises(redis.AuthenticationError):
        redis.Redis.from_url(redis_url).ping()
    assert redis.Redis.from_url(redis_url, password=creds["redis_password"]).ping()


def test_the_first_stop_signal_disarms_both_so_a_second_cannot_cut_the_clean_stop_short() -> None:
    from wow_cli.up import _raise_stop, _StopRequestedError

    before = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        signal.signal(signal.SIGINT, _raise_stop)
        signal.signal(signal.SIGTERM, _raise_stop)
        with pytest.raises(_StopRequestedError):
            signal.raise_signal(signal.SIGTERM)  # runs the handler before it returns
        signal.raise_signal(signal.SIGINT)  # the stop is under way: these do nothing
        signal.raise_signal(signal.SIGTERM)
    finally:
        for sig, handler in before.items():
            signal.signal(sig, handler)
