"""The MQTT topic tree, as code.

Every topic lives under the versioned prefix ``wow/v1``. Builders refuse malformed ids; ``parse_topic`` turns
a received topic back into a typed value or raises ``TopicError``. ``TOPIC_SPECS`` records the QoS, retain
flag, message expiry and payload model of each topic; the AsyncAPI document is generated from it.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from pydantic import BaseModel

from wow_proto.commands import Ack, Command
from wow_proto.events import Event
from wow_proto.ids import InvalidIdError, check_event_kind, check_service_name, check_vessel_id
from wow_proto.rtk import RtkCorrection
from wow_proto.telemetry import Telemetry, VesselStatus

PREFIX = "wow/v1"
SHARE_PREFIX = "$share/"


class TopicError(ValueError):
    """A topic string is not part of the tree, or carries a malformed id."""


class TopicKind(StrEnum):
    TELEMETRY = "telemetry"
    STATUS = "status"
    CMD = "cmd"
    ACK = "ack"
    FLEET_CMD = "fleet-cmd"
    RTK = "rtk"
    EVENT = "event"


@dataclass(frozen=True, slots=True)
class TopicSpec:
    kind: TopicKind
    template: str
    """The topic with {placeholders}."""
    qos: int
    retain: bool
    message_expiry_s: int | None
    """MQTT v5 message expiry interval [s]; None means the message never expires in the broker."""
    payload: type[BaseModel]
    publisher: str
    subscribers: str
    summary: str


TOPIC_SPECS: dict[TopicKind, TopicSpec] = {
    spec.kind: spec
    for spec in (
        TopicSpec(
            TopicKind.TELEMETRY,
            PREFIX + "/vessels/{vessel_id}/telemetry",
            0,
            False,
            2,
            Telemetry,
            "vessel agent",
            "telemetry service, Studio (via SSE)",
            "10 Hz state, payload and link telemetry; stale after 2 s so never queued for long.",
        ),
        TopicSpec(
            TopicKind.STATUS,
            PREFIX + "/vessels/{vessel_id}/status",
            1,
            True,
            None,
            VesselStatus,
            "vessel agent (and the broker, as its last will)",
            "telemetry, operator",
            "Retained availability; the last will publishes availability=offline.",
        ),
        TopicSpec(
            TopicKind.CMD,
            PREFIX + "/vessels/{vessel_id}/cmd",
            1,
            False,
            30,
            Command,
            "operator",
            "that vessel only",
            "Signed command to one vessel; expires in the broker after 30 s.",
        ),
        TopicSpec(
            TopicKind.ACK,
            PREFIX + "/vessels/{vessel_id}/ack",
            1,
            False,
            60,
            Ack,
            "vessel agent",
            "operator",
            "Result of one command, matched by seq and nonce.",
        ),
        TopicSpec(
            TopicKind.FLEET_CMD,
            PREFIX + "/fleet/cmd",
            1,
            False,
            30,
            Command,
            "operator",
            "every vessel",
            "Signed command to the whole fleet.",
        ),
        TopicSpec(
            TopicKind.RTK,
            PREFIX + "/rtk/rtcm",
            0,
            False,
            2,
            RtkCorrection,
            "RTK relay (operator)",
            "every vessel",
            "RTCM3 corrections; never retained, useless after 2 s.",
        ),
        TopicSpec(
            TopicKind.EVENT,
            PREFIX + "/events/{service}/{kind}",
            1,
            False,
            300,
            Event,
            "every shore service",
            "Studio, operator, telemetry",
            "Progress, results and alerts of the shore services.",
        ),
    )
}


@dataclass(frozen=True, slots=True)
class VesselTopic:
    kind: TopicKind
    vessel_id: str

    def __str__(self) -> str:
        return TOPIC_SPECS[self.kind].template.format(vessel_id=self.vessel_id)


@dataclass(frozen=True, slots=True)
class FleetCmdTopic:
    kind: TopicKind = TopicKind.FLEET_CMD

    def __str__(self) -> str:
        return TOPIC_SPECS[self.kind].template


@dataclass(frozen=True, slots=True)
class RtkTopic:
    kind: TopicKind = TopicKind.RTK

    def __str__(self) -> str:
        return TOPIC_SPECS[self.kind].template


@dataclass(frozen=True, slots=True)
class EventTopic:
    service: str
    event_kind: str
    kind: TopicKind = TopicKind.EVENT

    def __str__(self) -> str:
        return TOPIC_SPECS[self.kind].template.format(service=self.service, kind=self.event_kind)


Topic = VesselTopic | FleetCmdTopic | RtkTopic | EventTopic

_VESSEL_KINDS = {
    "telemetry": TopicKind.TELEMETRY,
    "status": TopicKind.STATUS,
    "cmd": TopicKind.CMD,
    "ack": TopicKind.ACK,
}


def _vessel(kind: TopicKind, vessel_id: str) -> str:
    return str(VesselTopic(kind, check_vessel_id(vessel_id)))


def telemetry(vessel_id: str) -> str:
    return _vessel(TopicKind.TELEMETRY, vessel_id)


def status(vessel_id: str) -> str:
    return _vessel(TopicKind.STATUS, vessel_id)


def cmd(vessel_id: str) -> str:
    return _vessel(TopicKind.CMD, vessel_id)


def ack(vessel_id: str) -> str:
    return _vessel(TopicKind.ACK, vessel_id)


def fleet_cmd() -> str:
    return str(FleetCmdTopic())


def rtk() -> str:
    return str(RtkTopic())


def event(service: str, kind: str) -> str:
    return str(EventTopic(check_service_name(service), check_event_kind(kind)))


def all_vessels(kind: TopicKind) -> str:
    """Subscription filter for one per-vessel topic across the fleet, e.g. wow/v1/vessels/+/telemetry."""
    if kind not in _VESSEL_KINDS.values():
        raise TopicError(f"{kind} is not a per-vessel topic")
    return TOPIC_SPECS[kind].template.format(vessel_id="+")


def all_events(service: str | None = None) -> str:
    """Subscription filter for every event, or for one service's events."""
    level = "+" if service is None else check_service_name(service)
    return f"{PREFIX}/events/{level}/#"


def shared(group: str, topic_filter: str) -> str:
    """An MQTT v5 shared subscription, so several workers split one stream."""
    check_service_name(group)
    return f"{SHARE_PREFIX}{group}/{topic_filter}"


def parse_topic(topic: str) -> Topic:
    """Turn a concrete topic back into its typed value; raise TopicError for anything off the tree."""
    if not topic.startswith(PREFIX + "/"):
        raise TopicError(f"topic {topic!r} is outside {PREFIX}/")
    levels = topic[len(PREFIX) + 1 :].split("/")
    try:
        return _parse_levels(levels, topic)
    except InvalidIdError as exc:
        raise TopicError(str(exc)) from exc


def _parse_levels(levels: list[str], topic: str) -> Topic:
    match levels:
        case ["vessels", vessel_id, leaf] if leaf in _VESSEL_KINDS:
            return VesselTopic(_VESSEL_KINDS[leaf], check_vessel_id(vessel_id))
        case ["fleet", "cmd"]:
            return FleetCmdTopic()
        case ["rtk", "rtcm"]:
            return RtkTopic()
        case ["events", service, kind]:
            return EventTopic(check_service_name(service), check_event_kind(kind))
    raise TopicError(f"topic {topic!r} is not in the wow/v1 tree")


def spec_of(topic: str) -> TopicSpec:
    return TOPIC_SPECS[parse_topic(topic).kind]


def strip_share(topic_filter: str) -> str:
    """The plain filter under a $share/<group>/ prefix."""
    if topic_filter.startswith(SHARE_PREFIX):
        parts = topic_filter.split("/", 2)
        if len(parts) < 3 or not parts[1]:
            raise TopicError(f"malformed shared subscription {topic_filter!r}")
        return parts[2]
    return topic_filter


def matches(topic_filter: str, topic: str) -> bool:
    """MQTT filter matching with + and #, knowing $share/<group>/ prefixes."""
    f_levels = strip_share(topic_filter).split("/")
    t_levels = topic.split("/")
    for i, f in enumerate(f_levels):
        if f == "#":
            # Earlier levels matched, and "#" also matches the parent level itself.
            return True
        if i >= len(t_levels):
            return False
        if f != "+" and f != t_levels[i]:
            return False
    return len(f_levels) == len(t_levels)
