"""Geometry shared by the show file and the project: the local ENU frame and the show area."""

from __future__ import annotations

from pydantic import Field, model_validator

from wow_proto.base import WowModel


class GeoPoint(WowModel):
    """A WGS-84 point: the origin of a show's local ENU frame."""

    lat_deg: float = Field(ge=-90.0, le=90.0, description="Latitude [deg; WGS-84]")
    lon_deg: float = Field(ge=-180.0, le=180.0, description="Longitude [deg; WGS-84]")
    alt_m: float = Field(default=0.0, ge=-1.0e4, le=1.0e4, description="Height above the ellipsoid [m]")


LOCAL_EXTENT_M = 1.0e5
"""Farthest a point of the local ENU frame may be from its origin [m]: a show area is kilometres across,
and the frame is flat only that far anyway."""
MAX_ANGLE_RAD = 1.0e6
"""Largest an angle [rad] or an angular rate [rad/s] may be on the wire: an angle may be unwrapped, not
that far, and what is computed from it stays finite."""


class Point2(WowModel):
    x_m: float = Field(ge=-LOCAL_EXTENT_M, le=LOCAL_EXTENT_M, description="East coordinate [m; local ENU]")
    y_m: float = Field(ge=-LOCAL_EXTENT_M, le=LOCAL_EXTENT_M, description="North coordinate [m; local ENU]")


class Polygon(WowModel):
    """A simple polygon in the local ENU frame, vertices in order (closing edge implied)."""

    points: list[Point2] = Field(min_length=3, max_length=1024, description="Vertices [m; local ENU]")

    @model_validator(mode="after")
    def _non_degenerate(self) -> Polygon:
        if abs(self.signed_area_m2()) < 1e-6:
            raise ValueError("polygon has zero area")
        return self

    def signed_area_m2(self) -> float:
        """Shoelace area [m²]; positive when counter-clockwise."""
        pts = self.points
        acc = 0.0
        for a, b in zip(pts, pts[1:] + pts[:1], strict=True):
            acc += a.x_m * b.y_m - b.x_m * a.y_m
        return acc / 2.0

    def as_xy(self) -> list[tuple[float, float]]:
        return [(p.x_m, p.y_m) for p in self.points]

    @classmethod
    def rectangle(cls, width_m: float, height_m: float) -> Polygon:
        """An axis-aligned rectangle centred on the ENU origin."""
        hw, hh = width_m / 2.0, height_m / 2.0
        corners = [(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)]
        return cls(points=[Point2(x_m=x, y_m=y) for x, y in corners])
