"""The clocks a device-facing loop reads, in one value, so that a bench can own time.

On the boat they are the system's. A bench can hand the drivers, the backend's loop and the emulated devices
one clock of its own that moves only when the code under test sleeps: a loaded machine then slows the
bench, and never changes what the boat's code sees.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Clocks:
    monotonic: Callable[[], float] = time.monotonic
    """Seconds on a clock that never steps [s; monotonic]."""
    realtime: Callable[[], float] = time.time
    """The system clock [s; UNIX time, UTC]."""
    sleep: Callable[[float], None] = time.sleep
    """Wait this long [s] on the monotonic clock."""


SYSTEM = Clocks()
"""The operating system's clocks: what runs on the boat."""
