"""The VVIZ drone-show interchange format (Verge Aero's, imported by Finale 3D), as a water show writes it.

A JSON object: header rates, an origin, event tags, and one performance per vehicle. A vehicle starts at
its home (``homeX/Y/Z``, heading ``homeH``) and each ``agentTraversal`` step adds its deltas after ``dt``
seconds (``1 / defaultPositionRate`` when it has none). A light payload is a list of colours, each held for
``frames`` frames of ``1 / defaultColorRate`` s (one frame when it has none).

Frames: ``coordinateFrame: "ogl"`` is X right, Y up, Z forward; a water show writes X = East, Y = up,
Z = North (our ENU with the last two axes swapped). Headings are degrees clockwise from North (the format's
pan is clockwise about the vertical), so heading_deg = 90 − degrees(heading_rad [ENU]).

A third party's format: unknown fields are ignored on reading, and the registry does not list it.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field
from pydantic.alias_generators import to_camel

VVIZ_VERSION = "1.0"


class VvizModel(BaseModel):
    model_config = ConfigDict(
        alias_generator=to_camel, populate_by_name=True, extra="ignore", frozen=True, allow_inf_nan=False
    )

    def dump(self) -> dict[str, object]:
        return self.model_dump(mode="json", by_alias=True, exclude_none=True)


class Rgb01(VvizModel):
    r: float = Field(ge=0, le=1, description="Red [1; 0–1]")
    g: float = Field(ge=0, le=1, description="Green [1; 0–1]")
    b: float = Field(ge=0, le=1, description="Blue [1; 0–1]")


class GlobalReferenceFrame(VvizModel):
    lat: float = Field(ge=-90, le=90, description="Latitude of the local origin [deg]")
    lon: float = Field(ge=-180, le=180, description="Longitude of the local origin [deg]")
    alt: float = Field(default=0.0, description="Altitude of the local origin [m]")


class EventTag(VvizModel):
    time: float = Field(ge=0, description="When it happens [s; show time]")
    tag_type: str = Field(alias="tagType", min_length=1, max_length=64)
    tag_id: str | None = Field(default=None, alias="tagID", max_length=200)
    color: Rgb01 | None = None


class TraversalStep(VvizModel):
    dx: float = Field(description="Change in X [m]")
    dy: float = Field(description="Change in Y (up) [m]")
    dz: float = Field(description="Change in Z (north) [m]")
    dh: float | None = Field(default=None, description="Change in heading, clockwise [deg]")
    dt: float | None = Field(default=None, gt=0, description="Time since the previous step [s]")


class AgentDescription(VvizModel):
    home_x: float = Field(alias="homeX", description="Start, east [m]")
    home_y: float = Field(alias="homeY", description="Start, up [m]")
    home_z: float = Field(alias="homeZ", description="Start, north [m]")
    home_h: float | None = Field(
        default=None, alias="homeH", description="Start heading, clockwise from north [deg]"
    )
    airframe: str | None = None
    agent_traversal: list[TraversalStep] = Field(alias="agentTraversal")


class ColorStep(VvizModel):
    r: int = Field(ge=0, le=255, description="Red [1; 0–255]")
    g: int = Field(ge=0, le=255, description="Green [1; 0–255]")
    b: int = Field(ge=0, le=255, description="Blue [1; 0–255]")
    frames: int | None = Field(default=None, ge=1, description="Held for this many colour frames [1]")


class LightPayload(VvizModel):
    type: Literal["Light"] = "Light"
    color_type: str | None = Field(default=None, alias="colorType")
    source_type: str | None = Field(default=None, alias="sourceType")
    payload_actions: list[ColorStep] = Field(alias="payloadActions")


class Performance(VvizModel):
    id: int = Field(ge=0, description="Vehicle number [1]")
    agent_description: AgentDescription = Field(alias="agentDescription")
    payload_description: list[LightPayload] = Field(default_factory=list, alias="payloadDescription")


class VvizShow(VvizModel):
    version: str = VVIZ_VERSION
    performance_name: str | None = Field(default=None, alias="performanceName")
    coordinate_frame: Literal["ogl"] = Field(default="ogl", alias="coordinateFrame")
    global_reference_frame: GlobalReferenceFrame | None = Field(default=None, alias="globalReferenceFrame")
    default_position_rate: float = Field(
        alias="defaultPositionRate", gt=0, description="Steps without dt [Hz]"
    )
    default_color_rate: float = Field(alias="defaultColorRate", gt=0, description="Colour frames [Hz]")
    time_offset_secs: float = Field(default=0.0, alias="timeOffsetSecs", description="Added to all times [s]")
    event_tags: list[EventTag] = Field(default_factory=list, alias="eventTags")
    performances: list[Performance] = Field(min_length=1)
