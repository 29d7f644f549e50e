"""GPS time on the Pi: the receiver's time pulse (PPS) marks whole GPS seconds on the local monotonic clock.

The ZED-F9P raises its time pulse at the top of every GPS second; the kernel timestamps the edge
(/dev/pps0) on the Pi's clock. NAV-TIMEGPS says which second it was (it arrives some tens of ms after the
epoch, so it names the edge before it, rounded). Between edges the Pi's oscillator carries the time, its
rate error measured from edge to edge. Without edges for a while the clock is in holdover; after
HOLDOVER_S, or before the first two edges with a valid time, it is invalid and the show clock must stop.

Pure: the caller passes monotonic times in (the PPS edge's kernel timestamp, the message's arrival) and
asks for GPS time at a monotonic time, so tests drive the clock entirely.
"""

from __future__ import annotations

from dataclasses import dataclass

from wow_proto.telemetry import ClockStatus

PPS_STALE_S = 1.5
"""No edge for this long: holdover [s]."""
HOLDOVER_S = 60.0
"""How long the oscillator alone is trusted [s]: at 50 ppm that is 3 ms, within a show's tolerance."""
EDGE_TOLERANCE_S = 0.05
"""An edge this far from a whole second after the last is a glitch, not the pulse [s]."""
MAX_RATE_PPM = 200.0
"""A measured oscillator error beyond this is a bad edge pair, not the crystal [ppm]."""


@dataclass
class GpsClock:
    """Disciplined GPS time from PPS edges and the receiver's time messages."""

    _edge_mono_s: float | None = None
    _edge_gps_s: float | None = None
    _rate: float = 1.0
    """GPS seconds per monotonic second (1 + the oscillator's error)."""
    _time_gps_s: float | None = None
    """The latest valid GPS time from the receiver, and when it arrived (monotonic)."""
    _time_mono_s: float = 0.0
    _edges: int = 0
    rejected_edges: int = 0

    def on_time(self, gps_s: float, valid: bool, arrived_mono_s: float) -> None:
        """A NAV-TIMEGPS (or TIM-TP) epoch: its GPS time [s], the receiver's validity, when it arrived."""
        if valid:
            self._time_gps_s, self._time_mono_s = gps_s, arrived_mono_s

    def on_pps(self, edge_mono_s: float) -> None:
        """A time-pulse edge, timestamped on the monotonic clock by the kernel."""
        if self._time_gps_s is None:
            return  # an edge with no name: wait for the receiver to say what time it is
        named = round(self._time_gps_s + (edge_mono_s - self._time_mono_s))
        if self._edge_mono_s is not None and self._edge_gps_s is not None:
            span_mono = edge_mono_s - self._edge_mono_s
            span_gps = named - self._edge_gps_s
            if span_gps <= 0 or abs(span_mono - span_gps) > EDGE_TOLERANCE_S + span_gps * MAX_RATE_PPM * 1e-6:
                self.rejected_edges += 1
                return
            rate = span_gps / span_mono
            if span_gps <= HOLDOVER_S:  # a rate from edges too far apart mixes in a lost-pulse gap
                self._rate = rate
        self._edge_mono_s, self._edge_gps_s = edge_mono_s, float(named)
        self._edges += 1

    def status(self, now_mono_s: float) -> ClockStatus:
        if self._edge_mono_s is None or self._edges < 2:
            return ClockStatus.INVALID
        since = now_mono_s - self._edge_mono_s
        if since <= PPS_STALE_S:
            return ClockStatus.SYNCED
        return ClockStatus.HOLDOVER if since <= HOLDOVER_S else ClockStatus.INVALID

    def coarse_gps_s(self, now_mono_s: float) -> float | None:
        """The receiver's last stated time carried forward (no PPS: good to the message latency, tens of
        ms), or None before it has said anything; for stamping samples while the clock is not yet valid."""
        if self._time_gps_s is None:
            return None
        return self._time_gps_s + (now_mono_s - self._time_mono_s)

    def gps_s(self, now_mono_s: float) -> float | None:
        """GPS time at a monotonic time [s], or None while the clock is invalid."""
        edge_mono, edge_gps = self._edge_mono_s, self._edge_gps_s
        if self.status(now_mono_s) is ClockStatus.INVALID or edge_mono is None or edge_gps is None:
            return None
        return edge_gps + (now_mono_s - edge_mono) * self._rate
