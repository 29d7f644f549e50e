"""Run a codec (ffmpeg) on bytes a client sent, under caps, so a hostile file fails its request and not
the host.

The caps are in place before the codec's first instruction: util-linux's `prlimit` sets them on itself and
then execs the codec (a `preexec_fn` would do the same but is not safe in a threaded server). Where there is
no `prlimit` command they are set from outside right after the spawn (`resource.prlimit`), which leaves the
codec's start-up uncapped; elsewhere only the timeout holds.
"""

from __future__ import annotations

import resource
import shutil
import subprocess
from dataclasses import dataclass

MEMORY_BYTES = 1 << 30
"""Address space a codec may map for one file: an AAC, ALAC or MP3 decode with a FLAC or LAME encoder needs
well under 100 MB, so a file that makes it allocate without bound fails instead of the host [B]."""
OUTPUT_BYTES = 4 << 30
"""Largest file a codec may write: 30 min of 8 channels at 96 kHz, 16-bit, uncompressed is 2.1 GB [B]."""


@dataclass(frozen=True)
class Ran:
    returncode: int
    stdout: bytes
    stderr: bytes


def run_confined(cmd: list[str], timeout_s: int, stdin: bytes | None = None) -> Ran:
    """Run cmd under `caps` (its CPU time capped at timeout_s too), feeding it stdin; a run past
    timeout_s [s] is killed and raises subprocess.TimeoutExpired."""
    feed = subprocess.PIPE if stdin is not None else subprocess.DEVNULL
    wrapper = shutil.which("prlimit")
    argv = [wrapper, *prlimit_args(timeout_s), "--", *cmd] if wrapper else cmd
    with subprocess.Popen(argv, stdin=feed, stdout=subprocess.PIPE, stderr=subprocess.PIPE) as proc:
        if wrapper is None:
            confine(proc.pid, timeout_s)
        try:
            out, err = proc.communicate(stdin, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            raise
    return Ran(proc.returncode, out, err)


def caps(cpu_s: int) -> dict[int, int]:
    """The caps, by resource: address space (MEMORY_BYTES), CPU time [s] and file size (OUTPUT_BYTES)."""
    return {resource.RLIMIT_AS: MEMORY_BYTES, resource.RLIMIT_CPU: cpu_s, resource.RLIMIT_FSIZE: OUTPUT_BYTES}


def prlimit_args(cpu_s: int) -> list[str]:
    """`caps` as options of util-linux's prlimit(1), soft and hard alike."""
    names = {resource.RLIMIT_AS: "as", resource.RLIMIT_CPU: "cpu", resource.RLIMIT_FSIZE: "fsize"}
    return [f"--{names[which]}={cap}:{cap}" for which, cap in caps(cpu_s).items()]


def confine(pid: int, cpu_s: int) -> None:
    """Set `caps` on a running process, from outside."""
    if not hasattr(resource, "prlimit"):
        return
    try:
        for which, cap in caps(cpu_s).items():
            resource.prlimit(pid, which, (cap, cap))
    except ProcessLookupError:
        pass  # it has already exited: nothing left to cap
