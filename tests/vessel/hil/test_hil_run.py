"""`wow-vessel hil` and `wow-vessel run --backend pi`: two processes, the boat's production code between
the emulated devices and a real broker, flying the built-in show at SITL accuracy."""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
from pathlib import Path

from wow_proto.hil import HilScore

SHOW_S = 90.0
MAX_RMSE_CM, MAX_RMSE_DEG = 3.0, 1.0
"""The issue's goals on lake-moderate. One vessel in SITL, 90 s of show after a 30 s pre-roll, scores
2.0–2.5 cm everywhere, and a heading RMSE whose median is 0.65° but which passes 1° on some seeds (4 of 19,
seeds 8–26; all of it the estimate). The run starts the show 25 s after the agent is ready
(`--start-lead`), as SITL's pre-roll does: with 5 s, the heading was still settling when the show began, and
this run scored 0.50–1.03° over runs."""


def _vessel(*args: str) -> list[str]:
    return [sys.executable, "-m", "wow_vessel.cli", *args]


AGENT_FIFO, HARDWARE_FIFO = 50, 60
"""Real-time priorities: the agent's, as its unit gives it on the Pi (deploy/vessel/wow-vessel.service:
SCHED_FIFO 50), and the emulator's above it. The emulator stands for hardware, which nothing on the boat can
starve, the agent included: threads of one FIFO priority never preempt each other, so at equal priority a
busy agent on two cores can hold the emulator off (a CI run at equal priority: the emulator 93 ms behind,
heading RMSE 1.07°)."""


def _scheduled(pid: int, priority: int) -> None:
    """SCHED_FIFO for the child. Without it, a busy shared CI machine measures its own load, not the
    boat's code (four busy loops beside this test: 81 cm / 25° RMSE; with it, 2.1 cm / 0.7°). Set on the
    child just after it starts, before its interpreter has made threads (they inherit it). Without the
    privilege, as it is."""
    with contextlib.suppress(OSError):
        os.sched_setscheduler(pid, os.SCHED_FIFO, os.sched_param(priority))


def test_the_agent_flies_the_show_through_the_production_drivers(
    tmp_path: Path, mqtt_url: str, unique: str
) -> None:
    vid = f"hil-{unique}"[:32].lower()
    root, config, score_out = tmp_path / "boat", tmp_path / "agent.toml", tmp_path / "score.json"
    env = {**os.environ, "WOW_FLEET_KEY": "hil-" + unique * 2}
    hil = subprocess.Popen(
        _vessel(
            "hil", "--device-root", str(root), "--scenario", "lake-moderate", "--broker", mqtt_url,
            "--vessel-id", vid, "--duration", str(SHOW_S), "--agent-config", str(config),
            "--score-out", str(score_out), "--max-rmse-cm", str(MAX_RMSE_CM),
            "--max-rmse-deg", str(MAX_RMSE_DEG),
        ),
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
    )  # fmt: skip
    _scheduled(hil.pid, HARDWARE_FIFO)
    try:
        _wait_for(config)
        agent_log = (tmp_path / "agent.log").open("wb")
        agent = subprocess.Popen(
            _vessel("run", "--config", str(config), "--device-root", str(root)),
            env=env, stdout=agent_log, stderr=subprocess.STDOUT,
        )  # fmt: skip
        _scheduled(agent.pid, AGENT_FIFO)
        try:
            out, _ = hil.communicate(timeout=SHOW_S + 150)
        finally:
            agent.terminate()
            agent.wait(15)
            agent_log.close()
    finally:
        if hil.poll() is None:
            hil.kill()
            hil.wait()
    text = out.decode()
    print(text)  # the run's RMSE, in the test log
    assert hil.returncode == 0, text + (tmp_path / "agent.log").read_text()[-3000:]
    score = HilScore.model_validate(json.loads(score_out.read_text()))
    assert score.show_s >= SHOW_S - 0.2 and score.samples >= SHOW_S * 10
    assert score.pos_rmse_m * 100 <= MAX_RMSE_CM and score.heading_rmse_deg <= MAX_RMSE_DEG
    assert score.ubx_frames > 0 and score.rtcm_frames > 0 and score.pwm_reads > 0
    assert agent.returncode == 0  # SIGTERM is a clean stop
    assert _escs_neutral(root)  # and the ESCs were left at neutral


def _wait_for(path: Path, timeout_s: float = 30.0) -> None:
    import time

    deadline = time.monotonic() + timeout_s
    while not path.exists():
        assert time.monotonic() < deadline, f"{path} never appeared"
        time.sleep(0.1)


def _escs_neutral(root: Path) -> bool:
    chips = sorted((root / "sys" / "class" / "pwm").glob("pwmchip*"))
    esc = next(c for c in chips if (c / "device").is_symlink())
    return all((esc / f"pwm{c}" / "duty_cycle").read_text().strip() == "1500000" for c in range(4))
