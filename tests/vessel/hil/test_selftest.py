"""`wow-vessel selftest` against the emulated boat: the table a crew reads at the dock, and its exit code."""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest


def _vessel(*args: str) -> list[str]:
    return [sys.executable, "-m", "wow_vessel.cli", *args]


@pytest.fixture
def emulated(tmp_path: Path, request: pytest.FixtureRequest) -> Iterator[tuple[Path, Path]]:
    """(device root, agent.toml) of a running `wow-vessel hil` with the faults the test names."""
    faults: list[str] = getattr(request, "param", [])
    root, config = tmp_path / "boat", tmp_path / "agent.toml"
    argv = _vessel("hil", "--device-root", str(root), "--scenario", "calm", "--agent-config", str(config))
    for f in faults:
        argv += ["--fault", f]
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 30
    while not (root / "dev" / "i2c-1").exists() or not config.exists():
        assert time.monotonic() < deadline and proc.poll() is None, "the emulator did not come up"
        time.sleep(0.1)
    yield root, config
    proc.terminate()
    proc.wait(10)


def _selftest(root: Path, config: Path, *extra: str, stdin: str = "") -> subprocess.CompletedProcess[str]:
    argv = _vessel("selftest", "--config", str(config), "--device-root", str(root), *extra)
    return subprocess.run(argv, input=stdin, capture_output=True, text=True, timeout=90, check=False)


def test_every_device_answers_and_each_thruster_draws_current(emulated: tuple[Path, Path]) -> None:
    done = _selftest(*emulated, "--spin", stdin="SPIN\n")
    assert done.returncode == 0, done.stdout + done.stderr
    rows = done.stdout.splitlines()
    for device in ("GNSS", "PPS", "IMU", "battery", "ESC front-left", "jet pump", "lights", "jet valve"):
        assert any(r.startswith(device) and " ok " in r for r in rows), (device, done.stdout)
    assert "RTK fixed" in done.stdout and "self-test passed" in done.stdout
    assert sum("spin" in r and "drew +" in r and " ok " in r for r in rows) == 4


@pytest.mark.parametrize("emulated", [["imu-unplugged", "esc-never-arms"]], indirect=True)
def test_an_unplugged_imu_and_an_unarmed_esc_fail_the_selftest(emulated: tuple[Path, Path]) -> None:
    done = _selftest(*emulated, "--spin", stdin="SPIN\n")
    assert done.returncode == 1
    imu = next(r for r in done.stdout.splitlines() if r.startswith("IMU"))
    assert "FAIL" in imu and "all ones" in imu
    assert sum("spin" in r and "FAIL" in r and "not armed" in r for r in done.stdout.splitlines()) == 4


def test_nothing_spins_without_the_typed_confirmation(emulated: tuple[Path, Path]) -> None:
    done = _selftest(*emulated, "--spin", stdin="yes\n")
    assert done.returncode == 2 and "nothing spun" in done.stderr
    assert "spin front-left" not in done.stdout


def test_a_missing_boat_fails_every_row(tmp_path: Path) -> None:
    config = tmp_path / "agent.toml"
    config.write_text(
        'vessel_id = "vessel-01"\nbroker = "mqtt://127.0.0.1:1"\nbackend = "pi"\n'
        "site_origin = { lat_deg = 46.0, lon_deg = 8.95, alt_m = 0.0 }\n"
    )
    done = _selftest(tmp_path / "nothing", config)
    assert done.returncode == 1
    rows = done.stdout.splitlines()
    assert len(rows) == 11 and all("FAIL" in r for r in rows)
