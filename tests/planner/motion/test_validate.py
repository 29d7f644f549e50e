"""The validator finds injected violations and names the clip that caused them."""

from __future__ import annotations

import numpy as np
import pytest
from wow_planner.motion.area import inside_depth_m
from wow_planner.motion.limits import Limits, limits_for
from wow_planner.motion.trajectory import Trajectory
from wow_planner.motion.validate import ClipSpan, validate
from wow_proto.ids import vessel_ids
from wow_proto.project import FleetConfig
from wow_proto.spatial import candidate_pairs

LIM = Limits(
    max_speed_mps=0.8,
    max_accel_mps2=0.5,
    max_yaw_rate_radps=1.0,
    separation_m=0.75,
    area_m=np.array([[-50.0, -50.0], [50.0, -50.0], [50.0, 50.0], [-50.0, 50.0]]),
    area_margin_m=1.0,
)
SPANS = [ClipSpan(0.0, 10.0, "m-1"), ClipSpan(10.0, 20.0, "tr-1"), ClipSpan(20.0, 30.0, "m-2")]


def _calm(n: int = 6) -> Trajectory:
    t = np.linspace(0.0, 30.0, 301)
    base = np.stack([np.arange(n) * 3.0, np.zeros(n)], -1)
    pos = np.repeat(base[:, None, :], len(t), axis=1) + np.stack([0.1 * np.sin(t / 5), 0 * t], -1)[None]
    return Trajectory.from_positions(t, pos)


def test_clean_show_passes() -> None:
    report = validate(_calm(), LIM, vessel_ids(6), SPANS)
    assert report.ok, report.violations
    assert report.min_separation_m == pytest.approx(3.0, abs=0.01)


def test_speed_violation_names_vessel_span_and_clip() -> None:
    traj = _calm()
    pos = traj.pos_m.copy()
    k = np.arange(120, 140)  # 12 s to 14 s: inside transition tr-1
    pos[2, k[0] :, 1] += np.cumsum(np.r_[np.full(len(k), 0.15), np.zeros(pos.shape[1] - k[-1] - 1)])
    report = validate(Trajectory.from_positions(traj.t_s, pos), LIM, vessel_ids(6), SPANS)
    speed = [v for v in report.violations if v.kind == "speed"]
    assert len(speed) == 1
    v = speed[0]
    assert v.vessel_ids == ["vessel-03"]
    assert v.clip_id == "tr-1"
    # The samples move at 1.5 m/s; the flown curve through the steps in and out overshoots that.
    assert 1.5 <= v.magnitude <= 1.5 * 1.25
    assert 11.8 <= v.t_start_s <= 12.1 and 13.9 <= v.t_end_s <= 14.2


def test_collision_between_samples_is_found_and_attributed() -> None:
    traj = _calm(2)
    pos = traj.pos_m.copy()
    # vessel 2 sweeps across vessel 1 during m-2 (22–24 s) at 0.75 m/s, within the speed limit.
    k0, k1 = 220, 240
    pos[1, k0 : k1 + 1, 0] = np.linspace(3.0, -4.5, k1 - k0 + 1)
    pos[1, k1 + 1 :, 0] = -4.5
    report = validate(Trajectory.from_positions(traj.t_s, pos), LIM, vessel_ids(2), SPANS)
    sep = [v for v in report.violations if v.kind == "separation"]
    assert sep and sep[0].vessel_ids == ["vessel-01", "vessel-02"]
    assert sep[0].clip_id == "m-2"
    assert sep[0].magnitude < 0.75


def test_boundary_violation_with_margin() -> None:
    traj = _calm()
    pos = traj.pos_m.copy()
    pos[5, 50:60, 0] = 49.5  # inside the polygon, but within the 1 m margin
    report = validate(Trajectory.from_positions(traj.t_s, pos), LIM, vessel_ids(6), SPANS)
    bound = [v for v in report.violations if v.kind == "boundary"]
    assert bound and bound[0].vessel_ids == ["vessel-06"] and bound[0].clip_id == "m-1"
    assert bound[0].magnitude == pytest.approx(0.5, abs=1e-6)


def test_teleport_is_a_continuity_violation() -> None:
    traj = _calm()
    pos = traj.pos_m.copy()
    pos[0, 200:, 0] += 10.0
    report = validate(Trajectory.from_positions(traj.t_s, pos), LIM, vessel_ids(6), SPANS)
    kinds = {v.kind for v in report.violations}
    assert "continuity" in kinds
    assert next(v for v in report.violations if v.kind == "continuity").clip_id in {"tr-1", "m-2"}


def test_polygon_depth() -> None:
    square = LIM.area_m
    depth = inside_depth_m(np.array([[0.0, 0.0], [49.0, 0.0], [51.0, 0.0]]), square)
    assert depth.tolist() == pytest.approx([50.0, 1.0, -1.0])


def test_spatial_hash_finds_exactly_the_close_pairs() -> None:
    rng = np.random.default_rng(3)
    pos = rng.uniform(0, 40, size=(300, 3, 2))
    i, j, k = candidate_pairs(pos, 1.5)
    found = set(zip(i.tolist(), j.tolist(), k.tolist(), strict=True))
    d = pos[:, None] - pos[None, :]
    dist = np.hypot(d[..., 0], d[..., 1])
    truth = {(a, b, c) for a, b, c in zip(*np.nonzero(dist <= 1.5), strict=True) if a < b}
    assert found == truth


def test_limits_derive_acceleration_from_the_vessel() -> None:
    lim = limits_for(FleetConfig(vessel_count=4))
    assert 0.3 < lim.max_accel_mps2 < 2.0
    assert lim.separation_m == pytest.approx(0.75)


def test_thrust_check_knows_the_x_drive() -> None:
    from dataclasses import replace

    from wow_proto.vessel import REFERENCE_VESSEL

    # Cruising east at 0.7 m/s needs 10·0.7 + 60·0.49 = 36.4 N: fine along a body axis (56.6 N available),
    # but too much along a diagonal, where only two thrusters push (40 N) … at 0.75 m/s (41 N).
    t = np.linspace(0, 10, 101)
    for speed, heading, ok in ((0.7, 0.0, True), (0.75, np.pi / 4, False), (0.75, 0.0, True)):
        pos = np.stack([speed * t, 0 * t], -1)[None]
        traj = Trajectory(t, pos, np.full((1, len(t)), heading))
        lim = replace(LIM, vessel=REFERENCE_VESSEL, max_speed_mps=0.8)
        report = validate(traj, lim, ["vessel-01"], [ClipSpan(0, 10, "m-1")])
        assert ({v.kind for v in report.violations} == set()) == ok, (speed, heading, report.violations)


def test_a_span_with_no_clip_at_its_start_is_blamed_on_the_clip_inside_it() -> None:
    from wow_planner.motion.validate import ClipIndex, ClipSpan

    idx = ClipIndex([ClipSpan(10.0, 20.0, "a"), ClipSpan(25.0, 30.0, "b")])
    assert idx.blame(12.0, 40.0) == "a"
    assert idx.blame(0.0, 40.0) == "a"  # held before clip a starts
    assert idx.blame(21.0, 26.0) == "b"
    assert idx.blame(21.0, 24.0) is None
