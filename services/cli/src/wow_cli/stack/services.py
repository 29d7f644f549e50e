"""The shore services ``wow up`` starts, with their env prefixes and preferred ports."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class ServiceDef:
    name: str
    module: str
    env_prefix: str
    port: int
    summary: str


SERVICES: tuple[ServiceDef, ...] = (
    ServiceDef("audio", "wow_audio", "WOW_AUDIO_", 8701, "audio upload and analysis"),
    ServiceDef("planner", "wow_planner", "WOW_PLANNER_", 8702, "choreography engine and show compiler"),
    ServiceDef("showstore", "wow_showstore", "WOW_SHOWSTORE_", 8703, "projects, revisions and shows"),
    ServiceDef("telemetry", "wow_telemetry", "WOW_TELEMETRY_", 8704, "fleet telemetry and alerts"),
    ServiceDef("operator", "wow_operator", "WOW_OPERATOR_", 8705, "assignment, preflight and commands"),
)
GATEWAY = ServiceDef("gateway", "wow_cli.gateway", "WOW_GATEWAY_", 8700, "Studio and /api/<service>/ routes")
