"""Thruster ESCs on sysfs PWM, against a PWM tree in a temporary directory laid out as the kernel's."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from wow_vessel.drivers.pwm import (
    PERIOD_NS,
    Channel,
    PwmError,
    SysfsPwm,
    Thrusters,
    channel_dir,
    neutral_all,
)

CHANNELS = [Channel(0, 0), Channel(0, 1), Channel(0, 2), Channel(0, 3)]


def _tree(root: Path, exported: bool = True) -> None:
    """What the kernel shows once the pwm overlay is loaded (and, when exported, the channels)."""
    for ch in CHANNELS:
        chip = channel_dir(root, ch).parent
        chip.mkdir(parents=True, exist_ok=True)
        (chip / "export").write_text("")
        if exported:
            channel_dir(root, ch).mkdir(exist_ok=True)


def _read(root: Path, ch: Channel, name: str) -> int:
    return int((channel_dir(root, ch) / name).read_text())


def test_escs_arm_at_neutral_follow_rate_limited_and_stop_at_neutral(tmp_path: Path) -> None:
    _tree(tmp_path)
    now = [0.0]
    thrusters = Thrusters(
        [SysfsPwm(tmp_path, ch) for ch in CHANNELS], max_thrust_n=20.0, clock=lambda: now[0]
    )
    assert all(_read(tmp_path, ch, "period") == PERIOD_NS == 2_500_000 for ch in CHANNELS)
    assert thrusters.command(np.array([20.0, -20.0, 5.0, 1.0])).tolist() == [1500.0] * 4  # arming: neutral
    now[0] = 3.0
    assert all(_read(tmp_path, ch, "duty_cycle") == 1_500_000 for ch in CHANNELS)
    assert all(_read(tmp_path, ch, "enable") == 1 for ch in CHANNELS)
    pulses = [thrusters.command(np.array([20.0, -20.0, 5.0, np.nan])) for _ in range(6)]
    assert pulses[0].tolist() == [1580.0, 1420.0, 1580.0, 1500.0]  # 80 µs a step at most; NaN is neutral
    assert pulses[-1].tolist() == [1900.0, 1100.0, 1600.0, 1500.0]
    assert _read(tmp_path, CHANNELS[0], "duty_cycle") == 1_900_000
    thrusters.close()
    assert all(_read(tmp_path, ch, "duty_cycle") == 1_500_000 for ch in CHANNELS)
    assert all(_read(tmp_path, ch, "enable") == 0 for ch in CHANNELS)


def test_a_missing_pwm_is_a_named_error_and_exec_stop_post_neutralises_what_exists(tmp_path: Path) -> None:
    with pytest.raises(PwmError, match="pwmchip0/pwm0"):
        SysfsPwm(tmp_path, CHANNELS[0])
    _tree(tmp_path)
    for ch in CHANNELS:
        (channel_dir(tmp_path, ch) / "duty_cycle").write_text("1900000\n")
    failed = neutral_all(tmp_path, [*CHANNELS, Channel(1, 0)])
    assert len(failed) == 1 and failed[0].startswith("pwmchip1/pwm0: [Errno 2] No such file")
    assert all(_read(tmp_path, ch, "duty_cycle") == 1_500_000 for ch in CHANNELS)


def test_the_neutral_command_is_what_the_unit_runs_after_any_stop(tmp_path: Path) -> None:
    from wow_vessel.cli import main as vessel_main

    _tree(tmp_path)
    for ch in CHANNELS:
        (channel_dir(tmp_path, ch) / "duty_cycle").write_text("1800000\n")
    assert vessel_main(["neutral", "--device-root", str(tmp_path)]) == 0
    assert all(_read(tmp_path, ch, "duty_cycle") == 1_500_000 for ch in CHANNELS)
    assert vessel_main(["neutral", "--device-root", str(tmp_path / "nowhere")]) == 1
    unit = (Path(__file__).parents[3] / "deploy" / "vessel" / "wow-vessel.service").read_text()
    assert "ExecStopPost=/opt/wow-vessel/venv/bin/wow-vessel neutral" in unit
    assert "RestartPreventExitStatus=78" in unit


def test_a_missing_boat_or_a_bad_config_exits_78_so_systemd_does_not_restart_loop(tmp_path: Path) -> None:
    from wow_vessel.cli import EX_CONFIG
    from wow_vessel.cli import main as vessel_main

    key = tmp_path / "key"
    key.write_text("k" * 32)
    config = tmp_path / "agent.toml"
    key.chmod(0o600)
    config.write_text(f'vessel_id = "vessel-01"\nbackend = "pi"\nfleet_key_file = "{key}"\n')
    assert vessel_main(["run", "--config", str(config)]) == EX_CONFIG == 78  # no broker: a bad config
    base = f'vessel_id = "vessel-01"\nbroker = "mqtt://127.0.0.1:1"\nfleet_key_file = "{key}"\n'
    config.write_text(base + 'backend = "pi"\n')
    assert vessel_main(["run", "--config", str(config)]) == EX_CONFIG  # the pi backend needs site_origin
    config.write_text(
        base + 'backend = "pi"\nsite_origin = { lat_deg = 46.0, lon_deg = 8.95, alt_m = 0.0 }\n'
    )
    argv = ["run", "--config", str(config), "--device-root", str(tmp_path / "no-boat")]
    assert vessel_main(argv) == EX_CONFIG  # no boat here: the GNSS UART is the first device missing
    argv = ["run", "--id", "vessel-01", "--broker", "mqtt://127.0.0.1:1"]
    assert vessel_main(argv) == EX_CONFIG  # no backend named anywhere: never a silent choice
