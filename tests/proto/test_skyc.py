"""The .skyc format as Skybrush's loader reads it: light bytecode both ways, Bézier trajectories, the
loader's refusals."""

from __future__ import annotations

import base64
import json
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError
from wow_proto import skyc

from tests.support.skyc import skyc_zip


@st.composite
def held_colours(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray]:
    """A sample-and-hold colour track at 10, 25 or 50 Hz, with runs of repeated colours."""
    rate = draw(st.sampled_from([10.0, 25.0, 50.0]))
    runs = draw(st.lists(st.tuples(st.integers(0, 255), st.integers(0, 255), st.integers(0, 255),
                                   st.integers(1, 40)), min_size=1, max_size=30))  # fmt: skip
    rgb = np.array([c[:3] for c in runs for _ in range(c[3])], dtype=np.uint8)
    return np.arange(len(rgb)) / rate, rgb


@given(held_colours())
@settings(max_examples=60, deadline=None)
def test_a_light_track_survives_the_bytecode(track: tuple[np.ndarray, np.ndarray]) -> None:
    times, rgb = track
    segments = skyc.decode_lights(skyc.encode_lights(times, rgb))
    period = times[1] - times[0] if len(times) > 1 else skyc.FRAME_S
    played = skyc.colors_at(segments, times + period / 2)  # mid-sample: away from rounded boundaries
    assert np.array_equal(played, rgb.astype(float))
    assert segments[-1][1] == pytest.approx(times[-1] + period, abs=skyc.FRAME_S / 2)


def test_the_player_runs_fades_loops_and_grays_like_skybrush() -> None:
    code = bytes([skyc.SET_COLOR, 255, 0, 0, 50, skyc.FADE_TO_COLOR, 0, 0, 255, 50])
    code += bytes([skyc.LOOP_BEGIN, 2, skyc.SET_WHITE, 5, skyc.SET_BLACK, 5, skyc.LOOP_END])
    code += bytes([skyc.SET_GRAY, 100, 0x80 | 0x2C, 0x01, skyc.END])  # 172 frames: a two-byte varuint
    segs = skyc.decode_lights(code)
    assert [round(s[0], 3) for s in segs] == [0.0, 1.0, 2.0, 2.1, 2.2, 2.3, 2.4]
    assert segs[-1][1] == pytest.approx(2.4 + 172 * 0.02)
    mid_fade = skyc.colors_at(segs, [1.5])[0]
    assert mid_fade == pytest.approx([127.5, 0, 127.5])
    assert skyc.colors_at(segs, [2.05, 2.15, 5.0]).tolist() == [[255] * 3, [0] * 3, [100] * 3]


@pytest.mark.parametrize(
    ("code", "why"),
    [
        (bytes([99]), "unknown"),
        (bytes([skyc.SET_COLOR, 1, 2]), "ends in the middle"),
        (bytes([skyc.LOOP_END]), "never began"),
        (bytes([skyc.LOOP_BEGIN, 0, skyc.SET_WHITE, 1, skyc.LOOP_END]), "too many segments"),
    ],
)
def test_a_broken_light_program_is_refused_with_the_reason(code: bytes, why: str) -> None:
    with pytest.raises(skyc.SkycError, match=why):
        skyc.decode_lights(code)


def test_a_cubic_segment_is_evaluated_at_its_time_fraction() -> None:
    traj = skyc.Trajectory.model_validate(
        {
            "version": 1,
            "points": [[0, [0, 0, 0]], [2, [3, 0, 0], [[1, 1, 0], [2, 1, 0]]], [4, [3, 0, 0]]],
            "takeoffTime": 10,
        }
    )
    got = traj.positions_at([9.0, 11.0, 13.0, 20.0])
    assert got[0].tolist() == [0, 0, 0] and got[3].tolist() == [3, 0, 0]  # held outside the trajectory
    assert got[1] == pytest.approx([1.5, 0.75, 0.0])  # u = 0.5 of the cubic
    assert got[2] == pytest.approx([3, 0, 0])  # a line segment between equal points


@pytest.mark.parametrize(
    "points",
    [
        [[2, [0, 0, 0]], [1, [1, 0, 0]]],  # time goes backwards
        [[0, [0, 0, 0]], [1, [1, 0, 0], [[0, 0, 0]] * 3]],  # quartic: not in the format
        [[0, [0, 0, float("nan")]]],
        [[0, [0, 0]]],
        [],
    ],
)
def test_trajectories_that_break_the_format_are_refused(points: list[Any]) -> None:
    with pytest.raises(ValidationError):
        skyc.Trajectory.model_validate({"version": 1, "points": points})


GOOD = {
    "version": 1,
    "swarm": {"drones": [{"type": "generic", "settings": {
        "trajectory": {"version": 1, "points": [[10, [1, 2, 3]]]},
        "lights": {"version": 1, "data": base64.b64encode(bytes([7, 127])).decode()},
        "yawControl": {"version": 1, "setpoints": [[10, 42]]}}}]},
    "environment": {"cameras": [{"name": "First camera", "position": [1, 2, 3]}]},
    "media": {"audio": {"data": {"$ref": "media/a.mp3"}, "mediaType": "audio/mpeg", "startTime": 0}},
}  # fmt: skip


def test_the_loaders_rules_accept_a_good_file_and_the_models_read_it() -> None:
    raw = skyc_zip(GOOD, {"media/a.mp3": b"ID3"})
    assert skyc.loader_problems(raw) == []
    show = skyc.SkycShow.model_validate(GOOD)
    assert show.swarm.drones[0].settings.yaw_control is not None
    assert show.media is not None and show.media.audio is not None
    assert show.media.audio.data.ref == "media/a.mp3"


def _without(path: list[str]) -> dict[str, Any]:
    spec: dict[str, Any] = json.loads(json.dumps(GOOD))
    node = spec
    for key in path[:-1]:
        node = node[key] if not isinstance(node, list) else node[int(key)]
    del node[path[-1]]
    return spec


@pytest.mark.parametrize(
    ("raw", "why"),
    [
        (b"PK not really", "not a .skyc"),
        (skyc_zip({**GOOD, "version": 2}, {"media/a.mp3": b""}), "version 1 files"),
        (skyc_zip({**GOOD, "swarm": {"drones": []}}, {"media/a.mp3": b""}), "no drones"),
        (
            skyc_zip(_without(["swarm", "drones", "0", "settings", "trajectory"]), {"media/a.mp3": b""}),
            "no trajectory",
        ),
        (skyc_zip(GOOD), "media/a.mp3 not in the file"),
        (skyc_zip({**GOOD, "environment": {"type": "underwater"}}, {"media/a.mp3": b""}), "environment type"),
    ],
)
def test_the_loaders_rules_refuse_broken_files(raw: bytes, why: str) -> None:
    assert any(why in p for p in skyc.loader_problems(raw)), skyc.loader_problems(raw)
