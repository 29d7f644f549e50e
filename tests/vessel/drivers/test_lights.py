"""WS2812 zones over SPI and the jet pump on PWM."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from wow_vessel.drivers.lights import PUMP_PERIOD_NS, RESET_BYTES, JetPump, LightZones, ws2812_spi
from wow_vessel.drivers.pwm import Channel, SysfsPwm, channel_dir
from wow_vessel.hardware import LEDS_PER_ZONE


def _decode(spi: bytes) -> bytes:
    """Back from SPI bits to LED bytes: each LED bit is three SPI bits, 110 for one and 100 for zero."""
    body = spi[: len(spi) - RESET_BYTES]
    assert set(spi[len(body) :]) == {0}
    bits = "".join(f"{b:08b}" for b in body)
    triples = [bits[i : i + 3] for i in range(0, len(bits), 3)]
    assert set(triples) <= {"110", "100"}
    led_bits = "".join("1" if t == "110" else "0" for t in triples)
    return bytes(int(led_bits[i : i + 8], 2) for i in range(0, len(led_bits), 8))


class Spi:
    def __init__(self) -> None:
        self.sent: list[bytes] = []

    def writebytes2(self, values: bytes) -> None:
        self.sent.append(bytes(values))


def test_every_byte_round_trips_through_the_spi_encoding() -> None:
    frame = bytes(range(256))
    assert _decode(ws2812_spi(frame)) == frame


def test_zones_go_out_grb_with_intensity() -> None:
    spi = Spi()
    lights = np.array([[255, 0, 0, 255], [0, 0, 255, 128], [10, 20, 30, 0]], dtype=np.uint8)
    LightZones(spi).show(lights)
    leds = _decode(spi.sent[0])
    assert len(leds) == 3 * sum(LEDS_PER_ZONE)
    assert leds[:3] == bytes([0, 255, 0]) and leds[24 * 3 : 24 * 3 + 3] == bytes([0, 0, 128])
    assert leds[-3:] == bytes(3)


def test_the_pump_follows_the_height_and_stops_with_the_valve(tmp_path: Path) -> None:
    ch = Channel(1, 0)
    channel_dir(tmp_path, ch).mkdir(parents=True)
    (channel_dir(tmp_path, ch).parent / "export").write_text("")
    jet = JetPump(SysfsPwm(tmp_path, ch, period_ns=PUMP_PERIOD_NS))

    def duty() -> int:
        return int((channel_dir(tmp_path, ch) / "duty_cycle").read_text())

    assert jet.set(True, 3.0) == pytest.approx(0.5) and duty() == PUMP_PERIOD_NS // 2
    assert jet.set(False, 3.0) == 0.0 and duty() == 0
    assert jet.set(True, float("nan")) == 0.0 and jet.set(True, 9.0) == 1.0
    jet.close()
    assert duty() == 0 and (channel_dir(tmp_path, ch) / "enable").read_text().strip() == "0"
