"""Hardware PWM through the kernel's sysfs interface: the four thruster ESCs (and the jet pump).

Works the same on a Pi 4 and a Pi 5 under Raspberry Pi OS Bookworm: the Pi 4 has only two PWM channels of
its own, so the four ESCs hang off a PCA9685 on I²C whose kernel driver (``dtoverlay=i2c-pwm-pca9685a``)
is a sysfs PWM chip like the SoC's (deploy/vessel/README.md has the wiring). Each channel lives at
``{root}/sys/class/pwm/pwmchip{N}/pwm{C}/`` with ``period``, ``duty_cycle`` and ``enable`` in nanoseconds;
``root`` is ``/`` on the boat and a directory of the emulator's in the hardware-in-the-loop run.

The ESCs arm at neutral (1500 µs) and must see neutral whenever the agent stops, however it stops: the
thrusters' ``close`` writes neutral before disabling, and ``neutral_all`` is what the unit's ExecStopPost
runs when the process is already gone.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from wow_vessel.hardware import NEUTRAL_US, SPAN_US, esc_pulse_us

F64 = npt.NDArray[np.float64]
ESC_HZ = 400.0
PERIOD_NS = round(1e9 / ESC_HZ)
MIN_US, MAX_US = NEUTRAL_US - SPAN_US, NEUTRAL_US + SPAN_US
MAX_STEP_US = 80.0
"""Largest change of one ESC's pulse per update (10 ms at 100 Hz: full range in 0.1 s) [µs]."""
ARM_S = 3.0
"""Neutral held after enabling before any thrust: the ESCs' arming sequence (their beeps) [s]."""


class PwmError(OSError):
    """A PWM channel that cannot be opened or written: a named fault, never a crash."""


@dataclass(frozen=True)
class Channel:
    chip: int
    channel: int


def channel_dir(root: Path, ch: Channel) -> Path:
    return root / "sys" / "class" / "pwm" / f"pwmchip{ch.chip}" / f"pwm{ch.channel}"


class SysfsPwm:
    """One PWM output: exported on open, period set, duty written in nanoseconds."""

    def __init__(self, root: Path, ch: Channel, period_ns: int = PERIOD_NS) -> None:
        self.dir = channel_dir(root, ch)
        chip = self.dir.parent
        try:
            if not self.dir.exists():
                (chip / "export").write_text(f"{ch.channel}\n")
            self._write("period", period_ns)
        except OSError as exc:
            raise PwmError(f"PWM {chip.name}/pwm{ch.channel}: {exc}") from exc
        self.period_ns = period_ns

    def _write(self, name: str, value: int) -> None:
        (self.dir / name).write_text(f"{value}\n")

    def duty_us(self, pulse_us: float) -> None:
        self._write("duty_cycle", round(pulse_us * 1000.0))

    def enable(self, on: bool) -> None:
        self._write("enable", int(on))


class Thrusters:
    """Four ESCs: armed at neutral, pulses rate-limited, neutral on close."""

    def __init__(
        self,
        outputs: list[SysfsPwm],
        max_thrust_n: float,
        arm_s: float = ARM_S,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if len(outputs) != 4:
            raise ValueError("four ESCs: front-left, front-right, rear-left, rear-right")
        self.outputs, self.max_thrust_n = outputs, max_thrust_n
        self.pulse_us = np.full(4, NEUTRAL_US)
        for out in outputs:
            out.duty_us(NEUTRAL_US)
            out.enable(True)
        self._clock = clock
        self._armed_at = clock() + arm_s

    @property
    def armed(self) -> bool:
        """The arming hold at neutral is over."""
        return self._clock() >= self._armed_at

    def command(self, thrust_n: F64) -> F64:
        """Drive the ESCs towards these thrusts [N] (neutral while arming); returns the pulses [µs]."""
        wanted = np.nan_to_num(np.asarray(thrust_n, dtype=np.float64)) if self.armed else np.zeros(4)
        want = esc_pulse_us(wanted, self.max_thrust_n)
        step = np.clip(want - self.pulse_us, -MAX_STEP_US, MAX_STEP_US)
        self.pulse_us = np.clip(self.pulse_us + step, MIN_US, MAX_US)
        for out, us in zip(self.outputs, self.pulse_us, strict=True):
            out.duty_us(float(us))
        return self.pulse_us.copy()

    def close(self) -> None:
        """Neutral first, then off: an ESC that loses its signal mid-pulse may hold its last command."""
        self.pulse_us[:] = NEUTRAL_US
        for out in self.outputs:
            out.duty_us(NEUTRAL_US)
        for out in self.outputs:
            out.enable(False)


def expected_current_a(thrust_n: F64, max_thrust_n: float, amps_at_max: float) -> float:
    """What the thrusters should draw for these thrusts [A]: a propeller's power grows as thrust^1.5."""
    frac = np.clip(np.abs(np.nan_to_num(np.asarray(thrust_n, dtype=np.float64))) / max_thrust_n, 0.0, 1.0)
    return float(amps_at_max * np.sum(frac**1.5))


def neutral_all(root: Path, channels: list[Channel]) -> list[str]:
    """Write neutral to every channel that exists (the unit's ExecStopPost); returns what failed."""
    failed = []
    for ch in channels:
        try:
            (channel_dir(root, ch) / "duty_cycle").write_text(f"{round(NEUTRAL_US * 1000)}\n")
        except OSError as exc:
            failed.append(f"pwmchip{ch.chip}/pwm{ch.channel}: {exc}")
    return failed
