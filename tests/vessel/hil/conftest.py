"""An emulated boat in a temporary directory, with the production devices opened against it, on a clock the
bench owns.

The emulator stands for hardware, which nothing on the machine can starve. Stepped by a thread against the
wall clock, it fell seconds behind on a loaded CI machine (the PPS went stale, and the boat's clock rightly
said holdover). Here it steps only when the backend's loop sleeps, up to the time the loop wakes: the
production code runs as on the boat, and the machine's load changes how long the test takes, not what it
sees.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from wow_proto.geo import GeoPoint
from wow_proto.vessel import REFERENCE_VESSEL
from wow_vessel.clocks import Clocks
from wow_vessel.hil.emulator import Fault, HilBoat
from wow_vessel.pi.boat import PiBoat, ThrustWatch
from wow_vessel.pi.devices import DeviceMap, open_devices

ORIGIN = GeoPoint(lat_deg=46.0, lon_deg=8.95, alt_m=0.0)


class Lockstep:
    """One clock for the bench: it starts at the UNIX time given and moves only in ``sleep``, which then
    steps the emulated boat through every tick begun by the time the sleeper wakes."""

    def __init__(self, unix_s: float) -> None:
        self.now_s = 0.0
        """[s; the bench's monotonic clock]"""
        self._unix_zero_s = unix_s
        self.boat: HilBoat | None = None
        self.clocks = Clocks(monotonic=self.monotonic, realtime=self.realtime, sleep=self.sleep)

    def monotonic(self) -> float:
        return self.now_s

    def realtime(self) -> float:
        """[s; UNIX time]"""
        return self._unix_zero_s + self.now_s

    def sleep(self, duration_s: float) -> None:
        self.now_s += max(0.0, duration_s)
        if self.boat is not None:
            self.boat.catch_up(self.now_s)


@dataclass
class Bench:
    root: Path
    hil: HilBoat
    clock: Lockstep
    boats: list[PiBoat] = field(default_factory=list)

    def boat(self, devices: DeviceMap | None = None) -> PiBoat:
        """The production backend on this bench's devices and clock (closed with the bench)."""
        m = devices or DeviceMap()
        clocks = self.clock.clocks
        dev = open_devices(self.root, m, ORIGIN, REFERENCE_VESSEL.thruster_max_n, clocks)
        boat = PiBoat(dev, ThrustWatch(REFERENCE_VESSEL.thruster_max_n, m.esc_amps_at_max), clocks)
        self.boats.append(boat)
        return boat

    def close(self) -> None:
        for boat in self.boats:
            boat.close()
        self.hil.close()


def start_bench(root: Path, faults: list[str], week_shift_s: int = 0) -> Bench:
    clock = Lockstep(time.time())
    hil = HilBoat(
        root, DeviceMap(), ORIGIN, scenario="calm", pose=(0.0, 0.0, 0.0),
        faults=[Fault.parse(f) for f in faults], week_shift_s=week_shift_s, clocks=clock.clocks,
    )  # fmt: skip
    hil.start()
    clock.boat = hil  # after start: the hull is built there, once the clock has reached a whole epoch
    return Bench(root, hil, clock)


@pytest.fixture
def bench_factory(tmp_path: Path) -> Iterator[object]:
    benches: list[Bench] = []

    def make(faults: list[str] | None = None, week_shift_s: int = 0) -> Bench:
        b = start_bench(tmp_path / f"root{len(benches)}", faults or [], week_shift_s)
        benches.append(b)
        return b

    yield make
    for b in benches:
        b.close()
