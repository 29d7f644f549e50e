"""`wow console`: its command language, its table, and scripted sends through a real operator service."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest
from wow_cli.console_cmd import ConsoleError, command_request, confirmed, parse, rows
from wow_cli.stack.ports import free_port
from wow_proto.commands import AbortArgs, LightsOffArgs
from wow_proto.events import AlertFlag
from wow_proto.examples import telemetry
from wow_proto.fleet import Deviation, FleetView, ShowScore, VesselView
from wow_proto.operator import CommandReport, CommandRequest

from tests.support.serving import wait_until_ready

CONSOLE_TIMEOUT_S = 180
"""One `wow console --send` run [s]: a few seconds on a quiet machine, past a minute on a loaded CI one."""


def test_lines_become_command_requests() -> None:
    assert command_request(parse("lights-off vessel-03")) == CommandRequest(
        vessel_id="vessel-03", args=LightsOffArgs()
    )
    assert command_request(parse("abort all")) == CommandRequest(args=AbortArgs())
    assert command_request(parse("rts vessel-01")).args.kind == "return_to_shore"
    for bad in ("", "lights-off", "explode vessel-01", "abort all now", "start", "upload a b"):
        with pytest.raises(ConsoleError):
            parse(bad)


def test_lines_that_move_boats_ask_first() -> None:
    assert parse("start " + "ab" * 32 + " 15").needs_confirmation
    for line in (
        "abort all",
        "lights-off vessel-02",
        "hold all",
        "resume vessel-01",
        "rts all",
        "lights-on all",
    ):
        assert parse(line).needs_confirmation, line
    assert not parse("preflight " + "ab" * 32).needs_confirmation and not parse("report").needs_confirmation
    assert not parse("list").needs_confirmation and not parse("help").needs_confirmation


def test_only_yes_sends() -> None:
    asked: list[str] = []

    def answer(reply: str):  # type: ignore[no-untyped-def]
        def ask(prompt: str) -> str:
            asked.append(prompt)
            return reply

        return ask

    assert confirmed("hold all", answer("yes")) and confirmed("hold all", answer(" YES "))
    assert not confirmed("hold all", answer("")) and not confirmed("hold all", answer("y"))
    assert all("'hold all' acts on boats" in p for p in asked)


def test_unknown_lines_and_wrong_arguments_say_what_is_wrong() -> None:
    with pytest.raises(ConsoleError, match="unknown command 'explode'"):
        parse("explode vessel-01")
    with pytest.raises(ConsoleError, match=r"usage: upload HASH"):
        parse("upload a b")
    with pytest.raises(ConsoleError, match="usage: abort VESSEL\\|all"):
        parse("abort")
    with pytest.raises(ConsoleError, match="cannot read"):
        parse('hold "vessel-01')


def test_the_table_shows_mode_deviation_rmse_battery_and_flags() -> None:
    dev = Deviation(
        show_time_s=1.0,
        position_m=0.034,
        heading_rad=0.0,
        expected_x_m=0.0,
        expected_y_m=0.0,
        expected_heading_rad=0.0,
    )
    fleet = FleetView(
        gps_time_s=1_450_000_000.0,
        vessels=[
            VesselView(
                vessel_id="vessel-01",
                telemetry=telemetry(),
                deviation=dev,
                flags=[AlertFlag.LOW_BATTERY],
                score=ShowScore(samples=10, pos_rmse_m=0.021, heading_rmse_rad=0.0, max_pos_m=0.05),
            ),
            VesselView(vessel_id="vessel-02"),
        ],
    )
    assert rows(fleet) == [
        ["vessel-01", "running", "3.4 cm", "2.1 cm", "82 %", "low-battery"],
        ["vessel-02", "—", "—", "—", "—", "ok"],
    ]


@pytest.mark.integration
def test_scripted_send_goes_through_the_operator(
    tmp_path: Path, redis_url: str, mqtt_url: str, unique: str
) -> None:
    port = free_port()
    env = os.environ | {
        "WOW_OPERATOR_DEV_MODE": "true",
        "WOW_OPERATOR_API_TOKEN": "test-token-123",
        "WOW_OPERATOR_REDIS_URL": redis_url,
        "WOW_OPERATOR_REDIS_PREFIX": f"wowtest-{unique}",
        "WOW_OPERATOR_MQTT_URL": mqtt_url,
        "WOW_OPERATOR_PORT": str(port),
        "WOW_OPERATOR_DATA_DIR": str(tmp_path),
    }
    with open(tmp_path / "operator.log", "wb") as log:
        proc = subprocess.Popen([sys.executable, "-m", "wow_operator"], env=env, stdout=log, stderr=log)
    try:
        wait_until_ready(f"http://127.0.0.1:{port}", proc, tmp_path / "operator.log")
        time.sleep(0.5)  # the broker connection comes up in the background
        args = [
            sys.executable,
            "-m",
            "wow_cli",
            "console",
            "--operator-url",
            f"http://127.0.0.1:{port}",
            "--token",
            "test-token-123",
            "--wait-s",
            "0",
            "--yes",
            "--send",
            "lights-off vessel-09",
        ]
        done = subprocess.run(
            [*args, "--json"], capture_output=True, text=True, timeout=CONSOLE_TIMEOUT_S, check=False
        )
        assert done.returncode == 0, done.stderr
        report = CommandReport.model_validate_json(done.stdout)
        assert report.command.seq >= int(report.command.issued_at_gps_s * 1000)  # numbered in GPS ms
        assert [(o.vessel_id, o.state) for o in report.outcomes] == [("vessel-09", "no_answer")]
        unconfirmed = subprocess.run(
            [a for a in args if a != "--yes"],
            capture_output=True,
            text=True,
            timeout=CONSOLE_TIMEOUT_S,
            check=False,
        )
        assert unconfirmed.returncode == 2 and "--yes" in unconfirmed.stderr
        bad = subprocess.run(
            [*args[:-1], "self-destruct vessel-09"],
            capture_output=True,
            text=True,
            timeout=CONSOLE_TIMEOUT_S,
            check=False,
        )
        assert bad.returncode == 2 and "unknown command 'self-destruct'" in bad.stderr
        table = subprocess.run(
            [*args[:-1], "hold vessel-09"],
            capture_output=True,
            text=True,
            timeout=CONSOLE_TIMEOUT_S,
            check=False,
        )
        assert table.returncode == 0, table.stderr
        assert "0 of 1 acked" in table.stdout and "no answer" in table.stdout  # a table, not raw JSON
        refused = subprocess.run(
            [*args[:-1], "start " + "ab" * 32 + " 5"],
            capture_output=True,
            text=True,
            timeout=CONSOLE_TIMEOUT_S,
            check=False,
        )
        assert refused.returncode == 1 and "refused (409)" in refused.stderr and "usage" not in refused.stderr
        token = {"Authorization": "Bearer test-token-123"}
        audit = httpx.get(f"http://127.0.0.1:{port}/v1/audit", headers=token).json()["entries"]
        assert [(e["kind"], e["target"]) for e in audit[:2]] == [
            ("hold", "vessel-09"),
            ("lights_off", "vessel-09"),
        ]
    finally:
        proc.terminate()
        proc.wait(10)
