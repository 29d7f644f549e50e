"""The wiring's pure conversions: thrust to ESC pulse, light zones to the LED byte stream."""

from __future__ import annotations

import numpy as np
from wow_vessel.hardware import esc_pulse_us, led_frame


def test_esc_pulses_are_linear_about_neutral_and_clamped() -> None:
    us = esc_pulse_us(np.array([0.0, 10.0, -20.0, 50.0]), 20.0)
    assert us.tolist() == [1500.0, 1700.0, 1100.0, 1900.0]


def test_led_frame_is_grb_per_led_with_intensity() -> None:
    lights = np.array([[255, 0, 0, 255], [0, 255, 0, 128], [0, 0, 0, 0]], dtype=np.uint8)
    frame = led_frame(lights)
    assert len(frame) == 3 * (24 + 36 + 24)
    assert frame[:3] == bytes([0, 255, 0])  # red is G=0, R=255, B=0
    assert frame[24 * 3 : 24 * 3 + 3] == bytes([128, 0, 0])
    assert frame[-3:] == bytes(3)
