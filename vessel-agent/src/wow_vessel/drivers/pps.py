"""The receiver's time pulse as the kernel's pps-gpio driver reports it (``dtoverlay=pps-gpio,gpiopin=4``).

The kernel stamps each edge in its interrupt handler and exposes the latest as text,
``/sys/class/pps/pps0/assert`` = ``<seconds>.<nanoseconds>#<sequence>`` on CLOCK_REALTIME. Reading that
file needs no ioctl and no library. The stamp is moved onto the monotonic clock here, because the
GPS clock must not jump when something steps the system time.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path


class PpsError(OSError):
    """The PPS device is missing or says something that is not an edge."""


def parse_assert(text: str) -> tuple[float, int] | None:
    """(edge [s; CLOCK_REALTIME], sequence number), or None before the first edge (``0.000000000#0``)."""
    stamp, sep, seq = text.strip().partition("#")
    if not sep:
        raise PpsError(f"not a PPS assert line: {text.strip()[:40]!r}")
    seconds, dot, nanos = stamp.partition(".")
    if not (seconds.isdigit() and dot and nanos.isdigit() and seq.isdigit()):
        raise PpsError(f"not a PPS assert line: {text.strip()[:40]!r}")
    n = int(seq)
    return (int(seconds) + int(nanos) * 1e-9, n) if n > 0 else None


class PpsInput:
    def __init__(
        self,
        path: Path,
        realtime: Callable[[], float] = time.time,
        monotonic: Callable[[], float] = time.monotonic,
    ) -> None:
        if not path.exists():
            raise PpsError(f"{path}: no PPS device (is the pps-gpio overlay enabled?)")
        self.path, self._real, self._mono = path, realtime, monotonic
        self._seq = 0
        self.edges = 0

    def poll(self) -> float | None:
        """The newest edge since the last call, on the monotonic clock [s], or None."""
        try:
            edge = parse_assert(self.path.read_text())
        except OSError as exc:
            raise PpsError(f"{self.path}: {exc}") from exc
        if edge is None or edge[1] == self._seq:
            return None
        self._seq = edge[1]
        self.edges += 1
        return self._mono() - (self._real() - edge[0])
