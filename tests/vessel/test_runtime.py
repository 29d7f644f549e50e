"""The runtime's loop on one simulated hull: what it must keep doing when a report cannot be made."""

from __future__ import annotations

import numpy as np
import pytest
from wow_vessel.link import LinkConfig, VesselLink

from tests.support.shows import line_show
from tests.support.solo import Solo


def test_a_telemetry_sample_the_wire_refuses_is_counted_and_the_loop_flies_on(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A non-finite estimate is no Telemetry (the wire refuses NaN); before that refusal the sample went out
    with nulls. Now it is counted and skipped, and the thrusters never wait on it."""
    # Never connected, so it counts every sample it is given.
    link = VesselLink(LinkConfig("mqtt://127.0.0.1:9", "vessel-01"))
    solo = Solo(line_show(), link=link)
    solo.run(1.0)
    offered = link.dropped
    assert offered == 10 and solo.runtime.unreportable == 0  # 10 Hz

    pose = solo.agent.nav.pose
    monkeypatch.setattr(solo.agent.nav, "pose", lambda: np.full(6, np.nan))
    solo.run(2.0)
    assert solo.runtime.unreportable == 20 and link.dropped == offered  # none offered, none lost silently

    monkeypatch.setattr(solo.agent.nav, "pose", pose)
    solo.run(1.0)
    assert link.dropped == offered + 10 and solo.runtime.unreportable == 20
