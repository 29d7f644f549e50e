"""What a running SITL vessel offers the test bench: injected faults and a ground-truth log.

``FaultWatcher`` polls a ``SimFaults`` JSON file (written by ``wow fault``) and applies it: a receiver clock
skew to the backend, a link cut to the LTE emulator. ``TruthLog`` writes the hull's true pose at 10 Hz as
JSON lines, so a run can be scored after the fact (minimum separation needs every hull, and each vessel is
its own process). Both run on the agent loop's thread, a few microseconds a step.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from pathlib import Path
from typing import IO

from pydantic import ValidationError
from wow_proto.sim import SimFaults, TruthSample

from wow_vessel.sim.backend import SitlBackend
from wow_vessel.sim.lte import LteEmulator

log = logging.getLogger(__name__)
POLL_S = 0.5
"""How often the fault file is looked at [s; simulation time]."""
TRUTH_PERIOD_S = 0.1
"""[s; simulation time]"""


class FaultWatcher:
    def __init__(
        self,
        path: Path,
        backend: SitlBackend,
        lte: LteEmulator | None,
        wall_s: Callable[[], float] = time.time,
    ) -> None:
        self.path, self.backend, self.lte, self.wall_s = path, backend, lte, wall_s
        self._mtime_ns: int | None = None
        self._next_poll_s = 0.0
        self.applied = SimFaults()

    def poll(self, sim_t_s: float) -> None:
        if sim_t_s < self._next_poll_s:
            return
        self._next_poll_s = sim_t_s + POLL_S
        try:
            mtime = self.path.stat().st_mtime_ns
        except FileNotFoundError:
            return
        if mtime == self._mtime_ns:
            return
        self._mtime_ns = mtime
        try:
            faults = SimFaults.model_validate_json(self.path.read_bytes())
        except (OSError, ValidationError) as exc:
            log.warning("ignoring fault file %s: %s", self.path, exc)
            return
        self.apply(faults)

    def apply(self, faults: SimFaults) -> None:
        self.backend.clock_offset_s = faults.clock_skew_s
        if self.lte is not None and faults.link_cut_until_unix_s is not None:
            self.lte.cut_for(max(0.0, faults.link_cut_until_unix_s - self.wall_s()))
        if faults != self.applied:
            log.info("SITL faults now %s", faults.model_dump_json())
        self.applied = faults


class TruthLog:
    def __init__(self, path: Path, backend: SitlBackend, true_gps_s: Callable[[], float]) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        self.backend, self.true_gps_s = backend, true_gps_s
        self._file: IO[str] = path.open("a", encoding="utf-8", buffering=1 << 16)
        self._next_s = 0.0

    def step(self, sim_t_s: float) -> None:
        if sim_t_s + 1e-9 < self._next_s:
            return
        self._next_s = sim_t_s + TRUTH_PERIOD_S
        tr = self.backend.truth()
        sample = TruthSample(gps_time_s=self.true_gps_s(), x_m=tr.x_m, y_m=tr.y_m, heading_rad=tr.heading_rad)
        self._file.write(sample.model_dump_json() + "\n")

    def close(self) -> None:
        self._file.close()
