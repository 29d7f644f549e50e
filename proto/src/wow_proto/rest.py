"""REST payloads that more than one service (or the Studio) shares."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from wow_proto.base import WowModel
from wow_proto.events import JobState
from wow_proto.flight import FlightFigures
from wow_proto.ids import ObjectId, VesselId


class ProblemFieldError(WowModel):
    """One field-level fault inside a problem document."""

    loc: list[str | int] = Field(description="Path to the bad field in the request")
    pointer: str = Field(description="RFC 6901 JSON pointer to the bad field, e.g. /tracks/motion/0/start_s")
    msg: str
    type: str


class Problem(WowModel):
    """RFC 9457 problem details, served as application/problem+json."""

    type: str = Field(default="about:blank")
    title: str
    status: int = Field(ge=400, le=599, description="HTTP status code [1]")
    detail: str | None = None
    instance: str | None = None
    errors: list[ProblemFieldError] | None = None


class Health(WowModel):
    status: Literal["ok"] = "ok"
    service: str


class CheckResult(WowModel):
    ok: bool
    detail: str | None = None


class Readiness(WowModel):
    ready: bool
    service: str
    checks: dict[str, CheckResult]


class ServiceInfo(WowModel):
    service: str
    version: str
    api_version: str
    proto_version: str


class JobStatus(WowModel):
    job_id: ObjectId
    kind: str = Field(max_length=32)
    state: JobState
    fraction: float = Field(ge=0.0, le=1.0, description="Completed fraction [1; 0–1]")
    message: str | None = None
    result_id: str | None = Field(default=None, description="What the job produced, e.g. a show id")


ViolationType = Literal["speed", "accel", "yaw_rate", "boundary", "separation", "continuity", "payload"]


class Violation(WowModel):
    """One feasibility fault, located precisely enough for the Studio to highlight it."""

    kind: ViolationType
    vessel_ids: list[VesselId] = Field(min_length=1, max_length=2)
    t_start_s: float = Field(description="Start of the violating span [s; show time]")
    t_end_s: float = Field(description="End of the violating span [s; show time]")
    magnitude: float = Field(description="Worst value reached, in `unit` [–]")
    limit: float = Field(description="The limit it breaks, in `unit` [–]")
    unit: str = Field(max_length=16, description="Unit of magnitude and limit, e.g. m/s")
    clip_id: ObjectId | None = Field(default=None, description="The clip that produced the motion")
    message: str = Field(max_length=500)


class ValidationReport(WowModel):
    ok: bool
    violations: list[Violation]
    min_separation_m: float | None = Field(
        default=None, description="Closest approach on the flown curve, a lower bound [m]"
    )
    max_speed_mps: float | None = Field(default=None, description="Largest speed on the flown curve [m/s]")
    max_accel_mps2: float | None = Field(
        default=None, description="Largest acceleration on the flown curve [m/s²]"
    )
    figures: FlightFigures | None = Field(
        default=None, description="Every figure on the flown curve, per vessel too (wow_proto.flight)"
    )
    speed_every_heading_mps: float | None = Field(
        default=None,
        description="Fastest the hull holds in every heading (thrust against drag on its weakest axis) [m/s]",
    )
    elapsed_s: float = Field(ge=0, description="Time the validation took [s]")


class LinkRequest(WowModel):
    """Ask a service for a capability link: GET of one of its paths without a header (an <audio> element,
    an EventSource), for a limited time."""

    path: str = Field(
        min_length=4, max_length=512, pattern=r"^/v1/[A-Za-z0-9._~/-]*$", description="The service's own path"
    )
    ttl_s: float = Field(default=3600.0, ge=10.0, le=86_400.0, description="How long the link is valid [s]")


class Link(WowModel):
    url: str = Field(description="path?cap=…, relative to the service")
    expires_unix_s: int = Field(description="When it stops working [s; Unix time]")
