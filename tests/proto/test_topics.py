"""The topic tree: builders and parsers are inverse, malformed ids never get through."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st
from wow_proto import topics
from wow_proto.ids import InvalidIdError
from wow_proto.topics import (
    TOPIC_SPECS,
    EventTopic,
    FleetCmdTopic,
    RtkTopic,
    TopicError,
    TopicKind,
    VesselTopic,
    matches,
    parse_topic,
)

vessel_ids = st.from_regex(r"\A[a-z0-9][a-z0-9_-]{0,31}\Z")
service_names = st.from_regex(r"\A[a-z][a-z0-9-]{0,31}\Z")
event_kinds = st.from_regex(r"\A[a-z][a-z0-9-]{0,47}\Z")
bad_ids = st.one_of(
    st.just(""),
    st.text(min_size=1, max_size=40).filter(lambda s: any(c in s for c in "/+#$ \x00ABC")),
    st.from_regex(r"\A[a-z0-9]{33,40}\Z"),
)
VESSEL_BUILDERS = {
    TopicKind.TELEMETRY: topics.telemetry,
    TopicKind.STATUS: topics.status,
    TopicKind.CMD: topics.cmd,
    TopicKind.ACK: topics.ack,
}


@given(vessel_ids, st.sampled_from(sorted(VESSEL_BUILDERS)))
def test_vessel_topics_round_trip(vessel_id: str, kind: TopicKind) -> None:
    topic = VESSEL_BUILDERS[kind](vessel_id)
    assert topic.startswith("wow/v1/vessels/")
    assert parse_topic(topic) == VesselTopic(kind, vessel_id)


@given(service_names, event_kinds)
def test_event_topics_round_trip(service: str, kind: str) -> None:
    assert parse_topic(topics.event(service, kind)) == EventTopic(service, kind)


def test_fleet_and_rtk_topics() -> None:
    assert topics.fleet_cmd() == "wow/v1/fleet/cmd"
    assert topics.rtk() == "wow/v1/rtk/rtcm"
    assert parse_topic("wow/v1/fleet/cmd") == FleetCmdTopic()
    assert parse_topic("wow/v1/rtk/rtcm") == RtkTopic()


@given(bad_ids, st.sampled_from(sorted(VESSEL_BUILDERS)))
def test_builders_refuse_malformed_vessel_ids(bad: str, kind: TopicKind) -> None:
    with pytest.raises(InvalidIdError):
        VESSEL_BUILDERS[kind](bad)


@given(bad_ids)
def test_parser_refuses_malformed_vessel_ids(bad: str) -> None:
    with pytest.raises(TopicError):
        parse_topic(f"wow/v1/vessels/{bad}/telemetry")


@pytest.mark.parametrize(
    "topic",
    [
        "wow/v2/fleet/cmd",
        "wow/v1/vessels/vessel-01",
        "wow/v1/vessels/vessel-01/telemetry/extra",
        "wow/v1/vessels/vessel-01/unknown",
        "wow/v1/events/audio",
        "wow/v1/rtk",
        "",
        "wow/v1/",
    ],
)
def test_parser_refuses_topics_off_the_tree(topic: str) -> None:
    with pytest.raises(TopicError):
        parse_topic(topic)


@given(vessel_ids, st.sampled_from(sorted(VESSEL_BUILDERS)))
def test_fleet_wide_filters_match_every_vessel(vessel_id: str, kind: TopicKind) -> None:
    topic = VESSEL_BUILDERS[kind](vessel_id)
    assert matches(topics.all_vessels(kind), topic)
    assert matches(topics.shared("telemetry", topics.all_vessels(kind)), topic)
    others = [k for k in VESSEL_BUILDERS if k != kind]
    assert not any(matches(topics.all_vessels(k), topic) for k in others)


@given(service_names, event_kinds)
def test_event_filters(service: str, kind: str) -> None:
    topic = topics.event(service, kind)
    assert matches(topics.all_events(), topic)
    assert matches(topics.all_events(service), topic)
    other = ("z" if service[0] != "z" else "y") + service[1:]  # a different, equally valid name
    assert not matches(topics.all_events(other), topic)


def test_hash_matches_parent_level_and_plus_matches_one_level() -> None:
    assert matches("wow/v1/#", "wow/v1")
    assert matches("wow/+/fleet/cmd", "wow/v1/fleet/cmd")
    assert not matches("wow/+", "wow/v1/fleet")
    with pytest.raises(TopicError):
        matches("$share//wow/#", "wow/v1")


def test_every_topic_documents_qos_retain_and_expiry() -> None:
    assert set(TOPIC_SPECS) == set(TopicKind)
    assert TOPIC_SPECS[TopicKind.STATUS].retain
    assert TOPIC_SPECS[TopicKind.TELEMETRY].qos == 0
    assert TOPIC_SPECS[TopicKind.ACK].qos == 1
    assert not TOPIC_SPECS[TopicKind.RTK].retain
    assert all(not s.retain for k, s in TOPIC_SPECS.items() if k != TopicKind.STATUS)
