"""The device files of one emulated boat under a directory, laid out as on the Pi.

- ``dev/ttyAMA0`` (or wherever agent.toml says): a symlink to a pseudo-terminal; the emulator holds the
  master side, so pyserial opens the slave exactly as it opens the real UART.
- ``sys/class/pwm/pwmchipN/pwmC/{period,duty_cycle,enable}``: plain files the driver writes and the
  emulator reads back; the ESC chip's ``device`` link names the PCA9685 as the kernel would.
- ``sys/class/pps/pps0/assert``: the kernel's PPS edge line, rewritten at every whole GPS second.
- ``dev/spidevB.C``, ``dev/i2c-N``, ``dev/gpiochipN``: Unix sockets of the bus stand-ins (``servers``).
"""

from __future__ import annotations

import os
import tty
from pathlib import Path

from wow_vessel.pi.devices import DeviceMap, under

PCA9685_NPWM = 16


def _pwm_chip_dir(root: Path, chip: int | str, number: int, npwm: int) -> Path:
    d = under(root, f"/sys/class/pwm/pwmchip{number}")
    d.mkdir(parents=True, exist_ok=True)
    (d / "npwm").write_text(f"{npwm}\n")
    (d / "export").write_text("")
    if isinstance(chip, str):
        device = under(root, f"/sys/devices/platform/i2c/{chip}")
        device.mkdir(parents=True, exist_ok=True)
        link = d / "device"
        if not link.is_symlink():
            link.symlink_to(device)
    for c in range(npwm):
        ch = d / f"pwm{c}"
        ch.mkdir(exist_ok=True)
        for name in ("period", "duty_cycle", "enable"):
            (ch / name).write_text("0\n")
    return d


def build_pwm(root: Path, m: DeviceMap) -> tuple[int, int]:
    """The ESC chip and the pump chip; returns their numbers."""
    pump = m.pump_pwm_chip if isinstance(m.pump_pwm_chip, int) else 0
    esc = m.esc_pwm_chip if isinstance(m.esc_pwm_chip, int) else (pump + 2)
    _pwm_chip_dir(root, m.pump_pwm_chip, pump, 2)
    if esc != pump:
        _pwm_chip_dir(root, m.esc_pwm_chip, esc, PCA9685_NPWM)
    return esc, pump


def build_pps(root: Path, m: DeviceMap) -> Path:
    path = under(root, m.pps)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("0.000000000#0\n")
    return path


def write_pps(path: Path, edge_unix_s: float, seq: int) -> None:
    """Atomic, as the kernel's read is: the reader never sees half a line."""
    sec = int(edge_unix_s)
    nsec = min(round((edge_unix_s - sec) * 1e9), 999_999_999)
    tmp = path.with_name(".assert.tmp")
    tmp.write_text(f"{sec}.{nsec:09d}#{seq}\n")
    tmp.replace(path)


class Pty:
    """The GNSS UART's far end: non-blocking, raw, and a full buffer drops bytes as a UART overrun does."""

    def __init__(self, root: Path, port: str) -> None:
        self.master, self._slave = os.openpty()
        tty.setraw(self._slave)
        os.set_blocking(self.master, False)
        self.link = under(root, port)
        self.link.parent.mkdir(parents=True, exist_ok=True)
        if self.link.is_symlink() or self.link.exists():
            self.link.unlink()
        self.link.symlink_to(os.ttyname(self._slave))
        self.dropped = 0

    def write(self, data: bytes) -> None:
        try:
            sent = os.write(self.master, data)
        except BlockingIOError:
            sent = 0
        self.dropped += len(data) - sent

    def read(self) -> bytes:
        try:
            return os.read(self.master, 65536)
        except (BlockingIOError, OSError):
            return b""

    def close(self) -> None:
        for fd in (self.master, self._slave):
            os.close(fd)
        self.link.unlink(missing_ok=True)
