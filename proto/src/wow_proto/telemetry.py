"""What a vessel reports about itself: telemetry at 10 Hz and a retained status."""

from __future__ import annotations

from enum import StrEnum
from typing import Literal

from pydantic import Field

from wow_proto.base import WowModel
from wow_proto.geo import LOCAL_EXTENT_M, MAX_ANGLE_RAD
from wow_proto.ids import Sha256Hex, VesselId
from wow_proto.timebase import GPS_TIME_DESC, GpsTime


class VesselMode(StrEnum):
    IDLE = "idle"
    LOADED = "loaded"
    ARMED = "armed"
    RUNNING = "running"
    FINISHED = "finished"
    HOLD = "hold"
    ABORTED = "aborted"
    RETURNING = "returning"
    FAULT = "fault"


class ClockStatus(StrEnum):
    SYNCED = "synced"
    """RTK-GPS time with PPS: the show clock is trustworthy."""
    HOLDOVER = "holdover"
    """PPS lost recently; the local oscillator carries the clock."""
    INVALID = "invalid"
    """No trustworthy GPS time: the show clock must not advance."""


class VesselFault(StrEnum):
    """Conditions a vessel reports about itself; the shore turns them into alerts."""

    GEOFENCE = "geofence"
    """Outside the show area (with margin): the vessel holds."""
    GPS_TIME_INVALID = "gps_time_invalid"
    """No trustworthy GPS time: the show clock is frozen and the vessel holds."""
    LOW_BATTERY = "low_battery"
    """Below the return threshold: the vessel returns to shore."""
    SOLVER_FALLBACK = "solver_fallback"
    """The MPC failed this tick; the previous safe command was kept, clamped."""
    HEADING_UNCONVERGED = "heading_unconverged"
    """The estimator has not yet found its heading: only the probing manoeuvre runs."""
    DARKENED = "darkened"
    """Lights and jet switched off by the operator."""
    GNSS_NO_FIX = "gnss_no_fix"
    """No usable GNSS fix for over 2 s (fix lost, or the receiver silent or sending garbage): the
    estimator dead-reckons and the vessel holds."""
    GNSS_RTK_FLOAT = "gnss_rtk_float"
    """The receiver's solution is not RTK-fixed (float, or no corrections: decimetres, not centimetres): a
    show does not start; a running one goes on and the operator is told."""
    IMU_FAULT = "imu_fault"
    """The IMU does not answer (a bus reading all ones, a failed read): the vessel stops its thrusters."""
    BATTERY_MONITOR = "battery_monitor"
    """No pack reading for over 5 s (an I²C NACK, a dead monitor): the charge is unknown, so the vessel
    returns to shore."""
    THRUST_FAULT = "thrust_fault"
    """The ESC outputs cannot be written, or thrust is commanded and no current drawn (an ESC that never
    armed, its power off): the vessel stops its thrusters."""
    ESTIMATE_INVALID = "estimate_invalid"
    """The estimator's state or uncertainty is not finite (a diverged filter): the controller would steer
    on nothing, so the vessel stops its thrusters until its agent is restarted."""


MAX_CURRENT_A = 10_000.0
"""Largest pack current a sample may report [A]: a short circuit's, not a float's."""
MAX_SPEED_MPS = 100.0
"""Fastest a reported velocity may be [m/s]: many times any hull's, and far from overflowing anything."""


class PoseState(WowModel):
    """Planar state x = [x, y, ψ, u, v, r]."""

    # Bounded so that what the shore computes from a sample stays finite: a position of 1e308 m is finite,
    # but its distance from the show is not.
    x_m: float = Field(ge=-LOCAL_EXTENT_M, le=LOCAL_EXTENT_M, description="Position east [m; local ENU]")
    y_m: float = Field(ge=-LOCAL_EXTENT_M, le=LOCAL_EXTENT_M, description="Position north [m; local ENU]")
    heading_rad: float = Field(
        ge=-MAX_ANGLE_RAD,
        le=MAX_ANGLE_RAD,
        description="Heading ψ, 0 = east, counter-clockwise positive [rad; ENU]",
    )
    surge_mps: float = Field(
        ge=-MAX_SPEED_MPS, le=MAX_SPEED_MPS, description="Surge velocity u [m/s; body frame]"
    )
    sway_mps: float = Field(
        ge=-MAX_SPEED_MPS, le=MAX_SPEED_MPS, description="Sway velocity v [m/s; body frame]"
    )
    yaw_rate_radps: float = Field(ge=-MAX_ANGLE_RAD, le=MAX_ANGLE_RAD, description="Yaw rate r [rad/s]")


class StateUncertainty(WowModel):
    position_std_m: float = Field(ge=0, description="1-σ horizontal position uncertainty [m]")
    heading_std_rad: float = Field(ge=0, description="1-σ heading uncertainty [rad]")


class ZoneLight(WowModel):
    r: int = Field(ge=0, le=255, description="Red [1; 0–255]")
    g: int = Field(ge=0, le=255, description="Green [1; 0–255]")
    b: int = Field(ge=0, le=255, description="Blue [1; 0–255]")
    intensity: float = Field(ge=0.0, le=1.0, description="Intensity [1; 0–1]")


class LightState(WowModel):
    """The three light zones of a vessel."""

    internal: ZoneLight
    waterline: ZoneLight
    submersible: ZoneLight


class JetState(WowModel):
    on: bool
    height_m: float = Field(ge=0.0, le=6.0, description="Laminar jet height [m]")


class BatteryState(WowModel):
    voltage_v: float = Field(ge=0, description="Pack voltage [V]")
    state_of_charge: float = Field(ge=0.0, le=1.0, description="State of charge [1; 0–1]")
    current_a: float = Field(
        default=0.0, ge=-MAX_CURRENT_A, le=MAX_CURRENT_A, description="Pack current, discharge positive [A]"
    )


class LinkStats(WowModel):
    rtt_ms: float | None = Field(default=None, ge=0, description="Last measured broker round trip [ms]")
    tx_msgs: int = Field(ge=0, description="Messages published since boot [1]")
    rx_msgs: int = Field(ge=0, description="Messages received since boot [1]")
    dropped_msgs: int = Field(ge=0, description="Telemetry messages dropped while offline [1]")
    reconnects: int = Field(ge=0, description="Broker reconnects since boot [1]")


class Telemetry(WowModel):
    """One telemetry sample, published at 10 Hz with QoS 0."""

    vessel_id: VesselId
    seq: int = Field(ge=0, description="Monotonic sample counter [1]")
    gps_time_s: GpsTime
    show_time_s: float | None = Field(
        default=None, description="Show clock when a show is loaded and started [s; show time]"
    )
    state: PoseState
    uncertainty: StateUncertainty
    thrust_n: tuple[float, float, float, float] = Field(
        description="Thruster outputs, front-left, front-right, rear-left, rear-right [N]"
    )
    lights: LightState
    jet: JetState
    battery: BatteryState
    mode: VesselMode
    clock: ClockStatus
    link: LinkStats
    show_hash: Sha256Hex | None = None
    show_slot: VesselId | None = Field(default=None, description="The show slot (track) the vessel flies")
    faults: list[VesselFault] = Field(default_factory=list, max_length=16)


class VesselStatus(WowModel):
    """The retained availability of a vessel. The broker publishes the offline form as the last will."""

    vessel_id: VesselId
    availability: Literal["online", "offline"]
    mode: VesselMode | None = None
    show_hash: Sha256Hex | None = None
    agent_version: str | None = Field(default=None, max_length=64)
    gps_time_s: float | None = Field(default=None, ge=0.0, description="Last GPS time seen " + GPS_TIME_DESC)
    home_x_m: float | None = Field(
        default=None, ge=-LOCAL_EXTENT_M, le=LOCAL_EXTENT_M, description="Home point east [m; local ENU]"
    )
    home_y_m: float | None = Field(
        default=None, ge=-LOCAL_EXTENT_M, le=LOCAL_EXTENT_M, description="Home point north [m; local ENU]"
    )

    @classmethod
    def offline(cls, vessel_id: str) -> VesselStatus:
        """The last-will payload: fixed at connect time, so it carries nothing that changes."""
        return cls(vessel_id=vessel_id, availability="offline")
