"""The fleet as the shore sees it: each vessel's latest state, its deviation from the show, and its flags.

Pure: times come in with every call (shore GPS time), so tests drive it exactly. Flags, and when they
change (raised or cleared) an ``Alert`` to publish:
- off-pattern: the reported position is more than ``off_pattern_m`` from the show at the vessel's own show
  time for longer than ``off_pattern_s``;
- stale clock: the vessel's show clock disagrees with its GPS clock by more than ``clock_tolerance_s``, or
  its GPS clock disagrees with the shore's: the shortest recent (receipt − send) time, which is the link's
  least latency plus any skew, sits more than ``clock_tolerance_s`` away from the fleet's median (or, with
  too few vessels to compare, outside [−tolerance, max_latency_s + tolerance]);
- stale telemetry: nothing heard for ``stale_s``; offline: the broker published the last will;
- low battery: below ``low_battery_soc``; geofence: the vessel reports it is outside the show area.
"""

from __future__ import annotations

import math
import statistics
from collections import deque
from dataclasses import dataclass, field

from wow_proto.events import Alert, AlertFlag
from wow_proto.fleet import ActiveShow, Deviation, VesselView
from wow_proto.show_sampler import Show
from wow_proto.telemetry import Telemetry, VesselFault, VesselStatus

OFFSET_WINDOW = 10
"""Samples (1 s at 10 Hz) over which the least receipt − send time is taken [1]."""


@dataclass(frozen=True)
class MonitorConfig:
    off_pattern_m: float = 0.5
    """[m]"""
    off_pattern_s: float = 2.0
    """[s]"""
    clock_tolerance_s: float = 0.1
    """[s]"""
    max_latency_s: float = 0.3
    """Longest believable one-way link latency, when there is no fleet to compare with [s]."""
    stale_s: float = 2.0
    """[s]"""
    low_battery_soc: float = 0.2
    """[1]"""


@dataclass
class _Vessel:
    vessel_id: str
    telemetry: Telemetry | None = None
    status: VesselStatus | None = None
    deviation: Deviation | None = None
    last_seen_s: float | None = None
    off_since_s: float | None = None
    offsets: deque[float] = field(default_factory=lambda: deque(maxlen=OFFSET_WINDOW))
    flags: set[AlertFlag] = field(default_factory=set)

    @property
    def offset_s(self) -> float | None:
        return min(self.offsets) if self.offsets else None


class FleetMonitor:
    def __init__(self, cfg: MonitorConfig | None = None) -> None:
        self.cfg = cfg or MonitorConfig()
        self.vessels: dict[str, _Vessel] = {}
        self.show: Show | None = None
        self.active: ActiveShow | None = None

    def set_show(self, show: Show | None, active: ActiveShow | None) -> None:
        self.show, self.active = show, active

    def _vessel(self, vid: str) -> _Vessel:
        return self.vessels.setdefault(vid, _Vessel(vid))

    # ---- inputs ------------------------------------------------------------------------------------
    def telemetry(self, t: Telemetry, received_gps_s: float) -> list[Alert]:
        v = self._vessel(t.vessel_id)
        v.telemetry, v.last_seen_s = t, received_gps_s
        v.offsets.append(received_gps_s - t.gps_time_s)
        v.deviation = self._deviation(t)
        wanted = {
            AlertFlag.OFF_PATTERN: self._off_pattern(v, t),
            AlertFlag.STALE_CLOCK: self._stale_clock(v, t),
            AlertFlag.STALE_TELEMETRY: False,
            AlertFlag.LOW_BATTERY: t.battery.state_of_charge < self.cfg.low_battery_soc,
            AlertFlag.GEOFENCE: VesselFault.GEOFENCE in t.faults,
        }
        if v.status is not None and v.status.availability == "online":
            wanted[AlertFlag.OFFLINE] = False
        return self._apply(v, wanted)

    def status(self, s: VesselStatus) -> list[Alert]:
        v = self._vessel(s.vessel_id)
        v.status = s
        return self._apply(v, {AlertFlag.OFFLINE: s.availability == "offline"})

    def tick(self, now_gps_s: float) -> list[Alert]:
        """Time passing with nothing heard is news too: stale telemetry."""
        out: list[Alert] = []
        for v in self.vessels.values():
            if v.last_seen_s is not None:
                stale = now_gps_s - v.last_seen_s > self.cfg.stale_s
                out += self._apply(v, {AlertFlag.STALE_TELEMETRY: stale})
        return out

    # ---- checks ------------------------------------------------------------------------------------
    def _deviation(self, t: Telemetry) -> Deviation | None:
        if self.show is None or t.show_time_s is None or t.vessel_id not in self.show.header.vessel_ids:
            return None
        m = self.show.motion_at(t.vessel_id, [t.show_time_s])
        ex, ey, eh = float(m["x_m"][0]), float(m["y_m"][0]), float(m["heading_rad"][0])
        s = t.state
        return Deviation(
            show_time_s=t.show_time_s,
            position_m=math.hypot(s.x_m - ex, s.y_m - ey),
            heading_rad=abs(math.remainder(s.heading_rad - eh, 2 * math.pi)),
            expected_x_m=ex,
            expected_y_m=ey,
            expected_heading_rad=eh,
        )

    def _off_pattern(self, v: _Vessel, t: Telemetry) -> bool:
        if v.deviation is None or v.deviation.position_m <= self.cfg.off_pattern_m:
            v.off_since_s = None
            return False
        if v.off_since_s is None:
            v.off_since_s = t.gps_time_s
        return t.gps_time_s - v.off_since_s > self.cfg.off_pattern_s

    def _stale_clock(self, v: _Vessel, t: Telemetry) -> bool:
        tol = self.cfg.clock_tolerance_s
        active = self.active
        if active is not None and t.show_time_s is not None:
            drift = t.show_time_s - (t.gps_time_s - active.start_gps_time_s)
            if abs(drift) > tol:
                return True  # the show clock ran away from the vessel's own GPS time
        mine = v.offset_s
        if mine is None or len(v.offsets) < OFFSET_WINDOW // 2:
            return AlertFlag.STALE_CLOCK in v.flags
        others = [o.offset_s for o in self.vessels.values() if o is not v and o.offset_s is not None]
        if len(others) >= 2:
            return abs(mine - statistics.median(others)) > tol
        return not (-tol <= mine <= self.cfg.max_latency_s + tol)

    def _apply(self, v: _Vessel, wanted: dict[AlertFlag, bool]) -> list[Alert]:
        out = []
        for flag, on in wanted.items():
            if on != (flag in v.flags):
                (v.flags.add if on else v.flags.discard)(flag)
                out.append(self._alert(v, flag, on))
        return out

    def _alert(self, v: _Vessel, flag: AlertFlag, on: bool) -> Alert:
        value, threshold = None, None
        if flag is AlertFlag.OFF_PATTERN and v.deviation is not None:
            value, threshold = v.deviation.position_m, self.cfg.off_pattern_m
        elif flag is AlertFlag.STALE_CLOCK:
            value, threshold = v.offset_s, self.cfg.clock_tolerance_s
        elif flag is AlertFlag.LOW_BATTERY and v.telemetry is not None:
            value, threshold = v.telemetry.battery.state_of_charge, self.cfg.low_battery_soc
        word = "raised" if on else "cleared"
        return Alert(
            vessel_id=v.vessel_id,
            flag=flag,
            active=on,
            value=value,
            threshold=threshold,
            message=f"{v.vessel_id}: {flag.value} {word}",
        )

    # ---- outputs -----------------------------------------------------------------------------------
    def view(self, vid: str) -> VesselView | None:
        v = self.vessels.get(vid)
        if v is None:
            return None
        return VesselView(
            vessel_id=vid,
            telemetry=v.telemetry,
            status=v.status,
            deviation=v.deviation,
            flags=sorted(v.flags),
            last_seen_gps_s=v.last_seen_s,
            clock_offset_s=v.offset_s,
        )

    def views(self) -> list[VesselView]:
        return [view for vid in sorted(self.vessels) if (view := self.view(vid)) is not None]
