"""Run a codec (ffmpeg) on bytes a client sent, under caps, so a hostile file fails its request and not
the host.

The caps are set from outside right after the spawn (`resource.prlimit`, Linux): a `preexec_fn` is not safe
in a threaded server, and the microseconds before the caps apply are spent in the codec's own start-up, not
in the file. Elsewhere only the timeout holds.
"""

from __future__ import annotations

import resource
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
    """Run cmd under `confine`'s caps (its CPU time capped at timeout_s too), feeding it stdin; a run past
    timeout_s [s] is killed and raises subprocess.TimeoutExpired."""
    feed = subprocess.PIPE if stdin is not None else subprocess.DEVNULL
    with subprocess.Popen(cmd, stdin=feed, stdout=subprocess.PIPE, stderr=subprocess.PIPE) as proc:
        confine(proc.pid, timeout_s)
        try:
            out, err = proc.communicate(stdin, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            raise
    return Ran(proc.returncode, out, err)


def confine(pid: int, cpu_s: int) -> None:
    """Cap a process's address space (MEMORY_BYTES), CPU time [s] and file size (OUTPUT_BYTES)."""
    if not hasattr(resource, "prlimit"):
        return
    caps = {resource.RLIMIT_AS: MEMORY_BYTES, resource.RLIMIT_CPU: cpu_s, resource.RLIMIT_FSIZE: OUTPUT_BYTES}
    try:
        for which, cap in caps.items():
            resource.prlimit(pid, which, (cap, cap))
    except ProcessLookupError:
        pass  # it has already exited: nothing left to cap
