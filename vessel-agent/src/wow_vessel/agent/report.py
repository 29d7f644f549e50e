"""What the agent tells the shore: telemetry samples and its retained status, as proto models."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from wow_proto.telemetry import (
    BatteryState,
    JetState,
    LightState,
    LinkStats,
    PoseState,
    StateUncertainty,
    Telemetry,
    VesselStatus,
    ZoneLight,
)

from wow_vessel import __version__
from wow_vessel.agent.core import VesselAgent
from wow_vessel.backend import Actuation, ClockReading


def _zone(rgbi: npt.NDArray[np.uint8]) -> ZoneLight:
    return ZoneLight(r=int(rgbi[0]), g=int(rgbi[1]), b=int(rgbi[2]), intensity=round(int(rgbi[3]) / 255, 4))


def lights_of(out: Actuation) -> LightState:
    z = out.lights_rgbi
    return LightState(internal=_zone(z[0]), waterline=_zone(z[1]), submersible=_zone(z[2]))


def telemetry(
    agent: VesselAgent,
    seq: int,
    clock: ClockReading,
    out: Actuation,
    soc: float,
    voltage_v: float,
    link: LinkStats,
) -> Telemetry:
    x = agent.nav.pose()
    show_t = agent.show_time_s()
    return Telemetry(
        vessel_id=agent.cfg.vessel_id,
        seq=seq,
        gps_time_s=float(clock.gps_s),
        show_time_s=None if show_t is None else round(float(show_t), 4),
        state=PoseState(
            x_m=float(x[0]),
            y_m=float(x[1]),
            heading_rad=float(x[2]),
            surge_mps=float(x[3]),
            sway_mps=float(x[4]),
            yaw_rate_radps=float(x[5]),
        ),
        uncertainty=StateUncertainty(
            position_std_m=agent.nav.position_std_m, heading_std_rad=agent.nav.heading_std_rad
        ),
        thrust_n=(
            float(out.thrust_n[0]),
            float(out.thrust_n[1]),
            float(out.thrust_n[2]),
            float(out.thrust_n[3]),
        ),
        lights=lights_of(out),
        jet=JetState(on=out.jet_on, height_m=float(np.clip(out.jet_height_m, 0.0, 6.0))),
        battery=BatteryState(voltage_v=voltage_v, state_of_charge=float(np.clip(soc, 0.0, 1.0))),
        mode=agent.mode,
        clock=clock.status,
        link=link,
        show_hash=agent.player.content_hash if agent.player else None,
        show_slot=agent.player.vessel_id if agent.player else None,
        faults=sorted(agent.faults),
    )


def status(agent: VesselAgent, clock: ClockReading) -> VesselStatus:
    return VesselStatus(
        vessel_id=agent.cfg.vessel_id,
        availability="online",
        mode=agent.mode,
        show_hash=agent.player.content_hash if agent.player else None,
        agent_version=__version__,
        gps_time_s=float(clock.gps_s),
        home_x_m=agent.cfg.home_x_m,
        home_y_m=agent.cfg.home_y_m,
    )
