"""One agent on one simulated hull, driven through the runtime exactly as on a boat, faster than real time."""

from __future__ import annotations

import math

import numpy as np
from wow_proto.commands import Ack, CommandArgs, LoadShowArgs
from wow_proto.show_codec import decode_show
from wow_proto.show_sampler import Show
from wow_proto.timebase import GpsSeconds
from wow_proto.vessel import REFERENCE_VESSEL as V
from wow_vessel.agent.core import AgentConfig, VesselAgent
from wow_vessel.link import VesselLink
from wow_vessel.runtime import AgentRuntime
from wow_vessel.sim.backend import SIM_GPS_EPOCH_S, SitlFleet, SitlSource
from wow_vessel.sim.commander import Commander
from wow_vessel.sim.scenario import load_scenario

KEY = b"solo-test-key-0123456789abcdef"


class Solo:
    def __init__(
        self,
        show_raw: bytes,
        *,
        scenario: str = "calm",
        start: tuple[float, float, float] = (-3.0, 0.0, 1.0),
        home: tuple[float, float] = (-3.0, -8.0),
        link: VesselLink | None = None,
        seed: int = 4,
        gps_epoch_s: float = SIM_GPS_EPOCH_S,
    ) -> None:
        """gps_epoch_s: the boat's GPS clock at sim zero; a test against the real operator passes GPS now."""
        self.raw = show_raw
        self.show = Show(decode_show(show_raw))
        self.fleet = SitlFleet(load_scenario(scenario), V, [start], seed=seed, gps_epoch_s=gps_epoch_s)
        self.backend = self.fleet.backends[0]
        cfg = AgentConfig(vessel_id="vessel-01", home_x_m=home[0], home_y_m=home[1])
        self.agent = VesselAgent(cfg, V, KEY)
        self.runtime = AgentRuntime(
            self.agent, self.backend, SitlSource(self.fleet, speed=0), link, fetch=lambda _url: self.raw
        )
        self.cmdr = Commander(KEY)
        self.start_gps: float | None = None

    @property
    def now(self) -> GpsSeconds:
        return self.backend.clock().gps_s

    def run(self, seconds: float) -> None:
        for _ in range(round(seconds * 100)):
            self.runtime.step()

    def send(self, args: CommandArgs) -> Ack:
        return self.runtime.submit(self.cmdr.make(args, self.now, "vessel-01"), self.now)

    def load(self) -> Ack:
        h = self.show.header.content_hash
        return self.send(
            LoadShowArgs(show_id=self.show.header.show_id, content_hash=h, url="http://shore/show")
        )

    def error_now(self) -> tuple[float, float]:
        """Ground-truth position [m] and heading [rad] error against the show at the current show time."""
        assert self.start_gps is not None
        tr = self.backend.truth()
        ref = self.show.state_at("vessel-01", float(self.now) - self.start_gps)
        return math.hypot(tr.x_m - ref.x_m, tr.y_m - ref.y_m), math.remainder(
            tr.heading_rad - ref.heading_rad, 2 * math.pi
        )

    def truth_xy(self) -> np.ndarray:
        tr = self.backend.truth()
        return np.array([tr.x_m, tr.y_m])
