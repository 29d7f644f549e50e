"""The jet's laminar valve: one GPIO output through libgpiod (``gpiod`` 2.x, the character device), which
works the same on a Pi 4 and a Pi 5 (sysfs GPIO is gone, and the Pi 5's header sits behind RP1)."""

from __future__ import annotations

from pathlib import Path
from typing import Protocol


class GpioLine(Protocol):
    def set(self, active: bool) -> None: ...


class GpioError(OSError):
    """The GPIO chip or line cannot be opened or driven."""


class GpiodLine:
    """The production line: requested as an output, inactive (valve shut) from the start."""

    def __init__(self, chip: Path, line: int, consumer: str = "wow-vessel") -> None:
        try:
            import gpiod
            from gpiod.line import Direction, Value
        except ImportError as exc:
            raise GpioError(
                "the gpiod package is not installed (install.sh installs it on the boat)"
            ) from exc
        self._on, self._off, self.line = Value.ACTIVE, Value.INACTIVE, line
        try:
            self._request = gpiod.request_lines(
                str(chip),
                consumer=consumer,
                config={line: gpiod.LineSettings(direction=Direction.OUTPUT, output_value=Value.INACTIVE)},
            )
        except OSError as exc:
            raise GpioError(f"{chip} line {line}: {exc}") from exc

    def set(self, active: bool) -> None:
        self._request.set_value(self.line, self._on if active else self._off)

    def close(self) -> None:
        self._request.release()


class Valve:
    """Open only while the jet runs; shut on close. Writes only on a change (a GPIO write is a syscall)."""

    def __init__(self, line: GpioLine) -> None:
        self.line, self.open = line, False
        self.line.set(False)

    def set(self, open_: bool) -> None:
        if open_ != self.open:
            self.line.set(open_)
            self.open = open_

    def close(self) -> None:
        self.line.set(False)
        self.open = False
