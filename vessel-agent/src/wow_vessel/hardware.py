"""The boat's wiring and the pure conversions between the agent's units and the devices'.

Wiring (Raspberry Pi 4 or 5, Raspberry Pi OS Bookworm; deploy/vessel/README.md has the overlays):
- Thrusters: four bidirectional ESCs on a PCA9685 PWM board (I²C 1 at 0x41, the kernel's pca9685 driver
  through ``dtoverlay=i2c-pwm-pca9685a``), channels 0–3 (front-left, front-right, rear-left, rear-right),
  400 Hz, 1100–1900 µs with 1500 µs neutral. The Pi 4 has only two PWM channels of its own, so one board
  serves both models the same way.
- Lights: three WS2812 strips (internal, waterline, submersible) on SPI1 MOSI (GPIO 20) through a level
  shifter, chained; each zone is one colour, so a frame is three GRB triples repeated per LED.
- Jet: the pump on the SoC's PWM (GPIO 12, 20 kHz; height ∝ pressure, calibrated per nozzle) and the
  laminar valve on GPIO 26 through libgpiod.
- GNSS: u-blox ZED-F9P on UART0 (/dev/ttyAMA0, 460800 baud): UBX NAV-PVT and NAV-TIMEGPS at 10 Hz in,
  RTCM3 out; its time pulse on GPIO 4 (``dtoverlay=pps-gpio,gpiopin=4``) disciplines the clock.
- IMU: BMI088 on SPI0 (accelerometer CE0 = GPIO 8, gyroscope CE1 = GPIO 7) at 100 Hz.
- Battery: INA226 on I²C 1 (0x40) for pack voltage and current.
``wow_vessel.pi`` opens all of it; ``wow-vessel hil`` emulates all of it.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

NEUTRAL_US = 1500.0
SPAN_US = 400.0
LEDS_PER_ZONE = (24, 36, 24)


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
