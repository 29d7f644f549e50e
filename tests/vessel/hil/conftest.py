"""An emulated boat in a temporary directory, with the production devices opened against it."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from wow_proto.geo import GeoPoint
from wow_proto.vessel import REFERENCE_VESSEL
from wow_vessel.hil.emulator import Fault, HilBoat
from wow_vessel.pi.boat import PiBoat, ThrustWatch
from wow_vessel.pi.devices import DeviceMap, open_devices

ORIGIN = GeoPoint(lat_deg=46.0, lon_deg=8.95, alt_m=0.0)


@dataclass
class Bench:
    root: Path
    hil: HilBoat
    stop: threading.Event
    thread: threading.Thread
    boats: list[PiBoat] = field(default_factory=list)

    def boat(self, devices: DeviceMap | None = None) -> PiBoat:
        """The production backend on this bench's devices (closed with the bench)."""
        m = devices or DeviceMap()
        dev = open_devices(self.root, m, ORIGIN, REFERENCE_VESSEL.thruster_max_n)
        boat = PiBoat(dev, ThrustWatch(REFERENCE_VESSEL.thruster_max_n, m.esc_amps_at_max))
        self.boats.append(boat)
        return boat

    def close(self) -> None:
        for boat in self.boats:
            boat.close()
        self.stop.set()
        self.thread.join(2)
        self.hil.close()


def start_bench(root: Path, faults: list[str], week_shift_s: int = 0) -> Bench:
    hil = HilBoat(
        root, DeviceMap(), ORIGIN, scenario="calm", pose=(0.0, 0.0, 0.0),
        faults=[Fault.parse(f) for f in faults], week_shift_s=week_shift_s,
    )  # fmt: skip
    hil.start()
    stop = threading.Event()
    thread = threading.Thread(target=hil.run, args=(stop,), daemon=True)
    thread.start()
    return Bench(root, hil, stop, thread)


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
