"""The telemetry service's REST contract: the fleet as the shore sees it, against the active show."""

from __future__ import annotations

from pydantic import Field

from wow_proto.base import WowModel
from wow_proto.events import Alert, AlertFlag
from wow_proto.ids import Sha256Hex, VesselId
from wow_proto.telemetry import Telemetry, VesselStatus
from wow_proto.timebase import GpsTime


class ActiveShow(WowModel):
    """The show being performed and its start on GPS time (set by the operator at start)."""

    content_hash: Sha256Hex
    start_gps_time_s: GpsTime


class Deviation(WowModel):
    """A vessel's reported state against the show at the vessel's own show time."""

    show_time_s: float = Field(description="The vessel's reported show time [s; show time]")
    position_m: float = Field(ge=0, description="Distance from the expected position [m]")
    heading_rad: float = Field(ge=0, description="Absolute heading difference [rad]")
    expected_x_m: float = Field(description="Expected east position [m; local ENU]")
    expected_y_m: float = Field(description="Expected north position [m; local ENU]")
    expected_heading_rad: float = Field(description="Expected heading [rad; ENU]")


class ShowScore(WowModel):
    """A vessel's reported deviation from the active show, accumulated since the show was set active."""

    samples: int = Field(ge=0, description="Samples scored [1]")
    pos_rmse_m: float = Field(ge=0, description="Position RMSE [m]")
    heading_rmse_rad: float = Field(ge=0, description="Heading RMSE [rad]")
    max_pos_m: float = Field(ge=0, description="Largest position deviation [m]")


class VesselView(WowModel):
    vessel_id: VesselId
    telemetry: Telemetry | None = None
    status: VesselStatus | None = None
    deviation: Deviation | None = None
    flags: list[AlertFlag] = Field(default_factory=list)
    last_seen_gps_s: float | None = Field(default=None, description="Shore GPS time of the last sample [s]")
    clock_offset_s: float | None = Field(
        default=None, description="Shortest recent (shore receipt − vessel send) time: latency plus skew [s]"
    )
    score: ShowScore | None = Field(default=None, description="Deviation statistics over the active show")


class FleetView(WowModel):
    gps_time_s: GpsTime
    active_show: ActiveShow | None = None
    vessels: list[VesselView]


class AlertRecord(WowModel):
    """An alert as the telemetry service logged it (a capped Redis stream)."""

    at_gps_s: GpsTime
    alert: Alert


class AlertLog(WowModel):
    alerts: list[AlertRecord]


class RunReport(WowModel):
    """After a show: how each vessel did (telemetry), how close two came (SITL ground truth), every flag."""

    content_hash: Sha256Hex | None = None
    vessels: dict[str, ShowScore]
    max_deviation_m: float = Field(ge=0, description="Largest reported deviation of any vessel [m]")
    min_separation_m: float | None = Field(
        default=None, ge=0, description="Closest ground-truth approach of two hulls, centre to centre [m]"
    )
    flags_raised: list[AlertRecord]
