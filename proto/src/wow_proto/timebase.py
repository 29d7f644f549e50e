"""GPS time and show time, kept apart.

GPS time counts SI seconds since 1980-01-06T00:00:00Z without leap seconds. Show time is GPS time minus the
show's start GPS time. Unix time appears only at the edges (wall clocks), converted here explicitly.
"""

from __future__ import annotations

from typing import Annotated, NewType

from pydantic import Field

GPS_EPOCH_UNIX_S = 315_964_800.0
"""Unix time of the GPS epoch 1980-01-06T00:00:00Z [s]."""
GPS_UTC_LEAP_S = 18.0
"""GPS − UTC offset in force since 2017-01-01 [s]."""

GpsSeconds = NewType("GpsSeconds", float)
ShowSeconds = NewType("ShowSeconds", float)

MAX_SHOW_S = 7200.0
"""The longest show, clip or imported path [s; show time]: two hours."""
GPS_TIME_DESC = "[s; GPS time since 1980-01-06, no leap seconds]"
GpsTime = Annotated[float, Field(ge=0.0, description=GPS_TIME_DESC)]
ShowTime = Annotated[float, Field(description="[s; show clock = GPS time − show start GPS time]")]


def gps_from_unix(unix_s: float) -> GpsSeconds:
    return GpsSeconds(unix_s - GPS_EPOCH_UNIX_S + GPS_UTC_LEAP_S)


def unix_from_gps(gps_s: float) -> float:
    return gps_s + GPS_EPOCH_UNIX_S - GPS_UTC_LEAP_S


def show_time(gps_s: GpsSeconds, start_gps_s: GpsSeconds) -> ShowSeconds:
    return ShowSeconds(gps_s - start_gps_s)


def gps_at_show_time(show_s: ShowSeconds, start_gps_s: GpsSeconds) -> GpsSeconds:
    return GpsSeconds(show_s + start_gps_s)
