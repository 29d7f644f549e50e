"""The `wow` command line registers a command's module only when that command runs."""

from __future__ import annotations

import subprocess
import sys

import pytest
from typer.testing import CliRunner
from wow_cli.main import COMMANDS, build

PROBE = """
import sys
from wow_cli.main import main
try:
    main({args!r})
except SystemExit:
    pass
heavy = [m for m in ("scipy", "wow_vessel", "httpx", "wow_proto.operator") if m in sys.modules]
print("HEAVY", ",".join(heavy))
"""


def _heavy_after(*args: str) -> set[str]:
    done = subprocess.run(
        [sys.executable, "-c", PROBE.format(args=list(args))], capture_output=True, text=True, check=False
    )
    line = next(x for x in done.stdout.splitlines() if x.startswith("HEAVY"))
    return {m for m in line.removeprefix("HEAVY").strip().split(",") if m}


def test_a_light_command_does_not_pay_for_the_others_imports() -> None:
    assert _heavy_after("version") == set()
    assert _heavy_after("env", "--help") == set()
    assert "scipy" not in _heavy_after("fault", "--help")  # the SITL fleet's scipy is for `wow report`


def test_the_console_still_gets_what_it_needs() -> None:
    assert {"httpx", "wow_proto.operator"} <= _heavy_after("console", "--help")


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_each_command_alone_answers_its_help(name: str) -> None:
    result = CliRunner().invoke(build(name), [name, "--help"])
    assert result.exit_code == 0, result.output
    assert "usage" in result.output.lower()  # `wow sim` forwards to the agent's argparse


def test_the_whole_help_lists_every_command_once() -> None:
    result = CliRunner().invoke(build(), ["--help"])
    assert result.exit_code == 0
    listed = [name for name in COMMANDS if f" {name} " in result.output]
    assert listed == list(COMMANDS)


def test_an_unknown_command_is_refused_with_the_list() -> None:
    result = CliRunner().invoke(build("nonsense"), ["nonsense"])
    assert result.exit_code != 0
    assert "No such command" in result.output
