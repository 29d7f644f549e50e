"""SITL-only contracts: faults injected into a running simulated vessel, and the ground truth it logs.

A simulated vessel (``wow-vessel run --backend sitl``) watches a small JSON file beside its show directory;
``wow fault`` writes it. Nothing here exists on a real boat.
"""

from __future__ import annotations

from pydantic import Field

from wow_proto.base import WowModel


class SimFaults(WowModel):
    """What to break, as of now. Absent fields leave that part healthy."""

    clock_skew_s: float = Field(
        default=0.0, ge=-60, le=60, description="Error added to the receiver's GPS time [s]"
    )
    link_cut_until_unix_s: float | None = Field(
        default=None, ge=0, description="The LTE link is dead until this wall time [s; Unix time]"
    )


class TruthSample(WowModel):
    """One line of a simulated vessel's ground-truth log (JSON lines, 10 Hz)."""

    gps_time_s: float = Field(description="True GPS time of the sample [s; GPS time]")
    x_m: float = Field(description="True east position [m; local ENU]")
    y_m: float = Field(description="True north position [m; local ENU]")
    heading_rad: float = Field(description="True heading [rad; ENU]")
