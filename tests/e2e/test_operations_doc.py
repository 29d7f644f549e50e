"""docs/operations.md works as written: every `bash` block of it, in order, in one shell, against a live
`wow up --vessels 4 --scenario calm` (the stack the page tells the reader to start).

The shell is the reader's: the repository's `wow` on PATH, `uv run` meaning "run it in the project", the
working directory holding `.wow`. The only change made to a line is a time limit on the `mosquitto_sub`
lines, which run until Ctrl-C: each must still be connected and subscribed when its 4 s are up (timeout's
exit status 124); a refused login or a bad topic ends it at once with another status, and fails the test.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.support.stack import wow_up

pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.realtime, pytest.mark.timeout(1500)]
DOC = Path(__file__).resolve().parents[2] / "docs" / "operations.md"
FENCE = re.compile(r"^```bash\n(.*?)^```", re.S | re.M)


def documented_lines(text: str) -> list[str]:
    """The lines of every ```bash block, in order (comments and blank lines kept: bash ignores them)."""
    return [line for block in FENCE.findall(text) for line in block.splitlines()]


def runnable(line: str) -> str:
    """The line as the test runs it: only the endless subscriptions get a time limit."""
    if line.lstrip().startswith("mosquitto_sub "):
        line = re.split(r"\s+#\s", line, maxsplit=1)[0]  # its comment would swallow the check
        check = '[ "$rc" -eq 124 ] || { echo "subscription ended with $rc" >&2; exit 1; }'
        return f"rc=0; timeout 4 {line} || rc=$?; {check}"
    return line


def script(lines: list[str]) -> str:
    shim = 'uv() { if [ "$1" = run ]; then shift; fi; "$@"; }'
    numbered = []
    for k, line in enumerate(lines, 1):
        numbered.append(f"echo '>>> doc line {k}' >&2")
        numbered.append(runnable(line))
    return "\n".join(["set -eo pipefail", shim, *numbered, "echo DOC-OK"])


def test_the_page_has_the_lines_this_test_is_about() -> None:
    lines = documented_lines(DOC.read_text())
    joined = "\n".join(lines)
    assert 'eval "$(uv run wow env)"' in joined and "mosquitto_sub" in joined and "curl" in joined
    assert not re.search(r"127\.0\.0\.1:\d+|-p 1883\d", joined), "a documented line names a port"
    assert ".wow/credentials.json" not in joined  # paths come from wow env


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    home = tmp_path_factory.mktemp("ops-doc")
    with wow_up(home / ".wow", "--vessels", "4", "--scenario", "calm", log=home / "up.log"):
        yield home


def test_every_documented_line_runs_against_a_live_stack(stack: Path) -> None:
    path = f"{Path(sys.executable).parent}:{os.environ.get('PATH', '')}"
    env = os.environ | {"PATH": path, "COLUMNS": "160"}
    env.pop("WOW_OPERATOR_URL", None)
    env.pop("WOW_TELEMETRY_URL", None)
    done = subprocess.run(
        ["bash", "-c", script(documented_lines(DOC.read_text()))],
        cwd=stack,
        env=env,
        capture_output=True,
        text=True,
        timeout=1400,
        check=False,
    )
    refusals = [
        line for line in done.stdout.splitlines() if " NO " in line or "FAIL" in line or "refused" in line
    ]
    where = "\n".join(
        [done.stderr[-3000:], "--- refusals ---", *refusals[:40], "--- stdout ---", done.stdout[-3000:]]
    )
    assert done.returncode == 0 and done.stdout.rstrip().endswith("DOC-OK"), where
    out = done.stdout
    assert "PASSED" in out  # the SITL verdict, as a person reads it
    assert "every vessel holds it" in out
    assert "preflight" in out and "PASS" in out
    assert re.search(r"abort → the fleet \(seq \d+\): \d of 4 acked", out), out[-3000:]
