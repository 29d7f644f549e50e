"""The three WS2812 light zones on SPI1 MOSI, and the jet's pump on PWM.

WS2812 timing from SPI: at 2.4 MHz each SPI bit lasts 417 ns, so a data bit of the LEDs is three SPI bits,
100 for a 0 (0.42 µs high) and 110 for a 1 (0.83 µs high), inside the LEDs' ±150 ns tolerance. A frame is
every LED's GRB bytes (``hardware.led_frame``) so encoded, then a low reset of at least 280 µs (the
WS2812B-V5's, longer than the original 50 µs). The SPI clock is the device's; no bit-banging, so the Pi 4
and the Pi 5 drive it the same way.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import numpy.typing as npt

from wow_vessel.drivers.pwm import SysfsPwm
from wow_vessel.hardware import led_frame

SPI_HZ = 2_400_000
RESET_BYTES = 90
"""300 µs of low at 2.4 MHz [bytes]."""
JET_MAX_M = 6.0
PUMP_PERIOD_NS = 50_000
"""20 kHz: above hearing, where the pump's driver wants it."""

_TABLE = np.zeros((256, 3), dtype=np.uint8)
for _v in range(256):
    _bits = 0
    for _k in range(8):
        _bits = (_bits << 3) | (0b110 if _v & (0x80 >> _k) else 0b100)
    _TABLE[_v] = [(_bits >> 16) & 0xFF, (_bits >> 8) & 0xFF, _bits & 0xFF]


class SpiWriter(Protocol):
    def writebytes2(self, values: bytes) -> None: ...


def ws2812_spi(frame: bytes) -> bytes:
    """The SPI bytes that send an LED frame (GRB per LED), reset included."""
    data = np.frombuffer(frame, dtype=np.uint8)
    return _TABLE[data].tobytes() + bytes(RESET_BYTES)


class LightZones:
    def __init__(self, spi: SpiWriter) -> None:
        self.spi = spi

    def show(self, lights_rgbi: npt.NDArray[np.uint8]) -> None:
        """Three zones × (r, g, b, intensity), as the show carries them."""
        self.spi.writebytes2(ws2812_spi(led_frame(lights_rgbi)))


class JetPump:
    """Nozzle height as pump duty (the pressure a column of height h needs grows linearly with h). The
    laminar valve is its own GPIO line (``drivers.valve``)."""

    def __init__(self, pump: SysfsPwm, max_height_m: float = JET_MAX_M) -> None:
        self.pump, self.max_height_m = pump, max_height_m
        self.pump.duty_us(0.0)
        self.pump.enable(True)

    def set(self, on: bool, height_m: float) -> float:
        """Returns the duty fraction written [1; 0–1]."""
        frac = float(np.clip(height_m / self.max_height_m, 0.0, 1.0)) if on and np.isfinite(height_m) else 0.0
        self.pump.duty_us(frac * self.pump.period_ns / 1000.0)
        return frac

    def close(self) -> None:
        self.pump.duty_us(0.0)
        self.pump.enable(False)
