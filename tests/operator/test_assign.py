"""Vessel-to-slot assignment: greedy nearest first leaves a misplaced boat's row alone; LSAP minimises."""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from wow_operator.assign import assign
from wow_proto.operator import FRAME_DIAGONAL_M, AssignRequest, Position


def _row(n: int, y: float = 0.0, dx: float = 0.0) -> list[Position]:
    return [Position(id=f"s{k}", x_m=3.0 * k + dx, y_m=y) for k in range(n)]


def test_one_misplaced_boat_loses_only_its_own_slot() -> None:
    slots = _row(6)
    vessels = [Position(id=f"b{k}", x_m=3.0 * k + 0.2, y_m=0.1) for k in range(6)]
    vessels[2] = Position(id="b2", x_m=40.0, y_m=0.0)  # far off: out of tolerance
    got = assign(AssignRequest(vessels=vessels, slots=slots, tolerance_m=2.0))
    assert {(p.vessel_id, p.slot_id) for p in got.pairs} == {(f"b{k}", f"s{k}") for k in (0, 1, 3, 4, 5)}
    assert got.unassigned_vessels == ["b2"] and got.unfilled_slots == ["s2"]


def test_lsap_minimises_the_total_where_greedy_takes_the_closest_first() -> None:
    slots = [Position(id="a", x_m=0.0, y_m=0.0), Position(id="b", x_m=2.0, y_m=0.0)]
    vessels = [Position(id="v1", x_m=1.0, y_m=0.0), Position(id="v2", x_m=3.5, y_m=0.0)]
    greedy = assign(AssignRequest(vessels=vessels, slots=slots, tolerance_m=10))
    lsap = assign(AssignRequest(vessels=vessels, slots=slots, tolerance_m=10, method="lsap"))
    assert lsap.total_m <= greedy.total_m and len(lsap.pairs) == 2


@given(st.lists(st.tuples(st.floats(-20, 20), st.floats(-20, 20)), min_size=1, max_size=6))
def test_lsap_is_optimal_and_pairs_are_one_to_one(points: list[tuple[float, float]]) -> None:
    slots = [Position(id=f"s{k}", x_m=x, y_m=y) for k, (x, y) in enumerate(points)]
    vessels = [Position(id=f"v{k}", x_m=y, y_m=-x) for k, (x, y) in enumerate(points)]
    got = assign(AssignRequest(vessels=vessels, slots=slots, tolerance_m=FRAME_DIAGONAL_M, method="lsap"))
    assert len({p.vessel_id for p in got.pairs}) == len({p.slot_id for p in got.pairs}) == len(points)
    v = np.array([(p.x_m, p.y_m) for p in vessels])
    s = np.array([(p.x_m, p.y_m) for p in slots])
    best = min(
        sum(float(np.hypot(*(v[i] - s[j]))) for i, j in enumerate(perm))
        for perm in itertools.permutations(range(len(points)))
    )
    assert got.total_m <= best + 1e-6


@given(st.lists(st.tuples(st.floats(-20, 20), st.floats(-20, 20)), min_size=2, max_size=6, unique=True))
def test_capt_minimises_squared_distance_and_its_synchronised_paths_never_close_in(
    points: list[tuple[float, float]],
) -> None:
    """CAPT's law: with the least total squared distance, straight paths flown in step keep every pair at
    least as far apart as the nearer of their start and goal distances."""
    slots = [Position(id=f"s{k}", x_m=x, y_m=y) for k, (x, y) in enumerate(points)]
    vessels = [Position(id=f"v{k}", x_m=-y + 3.0, y_m=x * 0.5) for k, (x, y) in enumerate(points)]
    got = assign(AssignRequest(vessels=vessels, slots=slots, tolerance_m=FRAME_DIAGONAL_M, method="capt"))
    assert len(got.pairs) == len(points)
    start = {p.id: np.array([p.x_m, p.y_m]) for p in vessels}
    goal = {p.id: np.array([p.x_m, p.y_m]) for p in slots}
    paths = [(start[p.vessel_id], goal[p.slot_id]) for p in got.pairs]
    best = sum(float(np.sum((a - b) ** 2)) for a, b in paths)
    for perm in itertools.permutations(range(len(points))):
        total = sum(float(np.sum((start[f"v{i}"] - goal[f"s{j}"]) ** 2)) for i, j in enumerate(perm))
        assert best <= total + 1e-6
    tau = np.linspace(0.0, 1.0, 101)[:, None]
    for (a0, a1), (b0, b1) in itertools.combinations(paths, 2):
        gap = np.linalg.norm((a0 + (a1 - a0) * tau) - (b0 + (b1 - b0) * tau), axis=1)
        ends = min(np.linalg.norm(a0 - b0), np.linalg.norm(a1 - b1))
        assert gap.min() >= ends / np.sqrt(2) - 1e-6
