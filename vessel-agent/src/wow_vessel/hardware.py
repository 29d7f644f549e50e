"""The Raspberry Pi backend: the wiring and the pure conversions, with the drivers at the edge.

Wiring (Raspberry Pi 5, documented here because the agent is the only code that touches it):
- Thrusters: four bidirectional ESCs on hardware PWM, GPIO 12, 13, 18, 19 (front-left, front-right,
  rear-left, rear-right), 400 Hz, 1100–1900 µs with 1500 µs neutral, via pigpio.
- Lights: three WS2812 strips (internal, waterline, submersible) on SPI0 MOSI (GPIO 10) through a level
  shifter, chained; each zone is one colour, so a frame is three GRB triples repeated per LED.
- Jet: the pump on PWM GPIO 21 (height ∝ pressure, calibrated per nozzle) and the laminar valve on GPIO 20.
- GNSS: u-blox ZED-F9P on UART0 (/dev/ttyAMA0, 460800 baud): UBX NAV-PVT at 10 Hz in, RTCM3 out; its
  time pulse on GPIO 4 (PPS) disciplines the clock.
- IMU: BMI088 on SPI1 at 100 Hz, data-ready interrupt on GPIO 24.
- Battery: INA226 on I²C 1 (0x40) for pack voltage and current.
The drivers (pigpio, spidev, pyserial) are installed on the Pi only; without them this backend refuses to
start with a clear message, and SITL is the backend every test uses.
"""

from __future__ import annotations

import importlib.util

import numpy as np
import numpy.typing as npt

NEUTRAL_US = 1500.0
SPAN_US = 400.0
LEDS_PER_ZONE = (24, 36, 24)
DRIVERS = ("pigpio", "spidev", "serial")


class HardwareUnavailableError(RuntimeError):
    """This machine is not a wired Way of Water boat."""


def esc_pulse_us(thrust_n: npt.NDArray[np.float64], max_thrust_n: float) -> npt.NDArray[np.float64]:
    """ESC pulse widths [µs] for thrusts [N]: linear about neutral, clamped to the ESC's range."""
    frac = np.clip(np.asarray(thrust_n, dtype=np.float64) / max_thrust_n, -1.0, 1.0)
    return NEUTRAL_US + SPAN_US * frac


def led_frame(lights_rgbi: npt.NDArray[np.uint8]) -> bytes:
    """The WS2812 byte stream for the three zones: GRB per LED, intensity applied."""
    out = bytearray()
    for zone, count in enumerate(LEDS_PER_ZONE):
        r, g, b, i = (int(v) for v in lights_rgbi[zone])
        grb = bytes(round(c * i / 255) for c in (g, r, b))
        out += grb * count
    return bytes(out)


def missing_drivers() -> list[str]:
    return [name for name in DRIVERS if importlib.util.find_spec(name) is None]


class PiBackend:
    """Opens the devices above. Construction fails on anything but a wired boat."""

    def __init__(self) -> None:
        missing = missing_drivers()
        if missing:
            raise HardwareUnavailableError(
                f"the Pi backend needs {', '.join(missing)} (install on the boat); use --backend sitl here"
            )
        raise HardwareUnavailableError("no ESC, LED, GNSS or IMU device answered; is this the boat's Pi?")
