"""Who a fleet command waits for: the vessels online, by their retained status or their telemetry."""

from __future__ import annotations

from wow_operator.shore import online_vessels
from wow_proto.fleet import FleetView, VesselView
from wow_proto.telemetry import VesselStatus


def _view(vid: str, availability: str | None) -> VesselView:
    status = None if availability is None else VesselStatus(vessel_id=vid, availability=availability)
    return VesselView(vessel_id=vid, status=status)


def test_offline_vessels_are_not_counted_online() -> None:
    fleet = FleetView(
        gps_time_s=1.4e9,
        vessels=[_view("vessel-01", "online"), _view("vessel-02", "offline"), _view("vessel-03", None)],
    )
    assert online_vessels(fleet) == ["vessel-01"]
