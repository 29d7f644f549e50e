"""Our show as .skyc: a file Skybrush's loader accepts, with our curve (to 1 cm), lights, yaw and music."""

from __future__ import annotations

import io
import itertools
import json
import math
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_planner.interop.audio_asset import AudioAssetError, mp3_of
from wow_planner.interop.skyc_export import (
    SkycExportError,
    export_skyc,
    fit_trajectory,
    light_colors,
)
from wow_proto import skyc
from wow_proto.show_sampler import Show
from wow_vessel.sim import testshow

from tests.support.audio import write_click_track

SHOW = Show.from_bytes(testshow.build(6))
Json = dict[str, Any]


def _de_casteljau(points: list[list[float]], u: float) -> list[float]:
    """A Bézier point by repeated interpolation: the test's own evaluator, not the product's."""
    while len(points) > 1:
        points = [[a + (b - a) * u for a, b in zip(p, q, strict=True)] for p, q in itertools.pairwise(points)]
    return points[0]


def _position(traj: Json, t: float) -> list[float]:
    pts = traj["points"]
    times = [p[0] + traj.get("takeoffTime", 0) for p in pts]
    if t <= times[0]:
        return list(pts[0][1])
    for k in range(1, len(pts)):
        if t <= times[k]:
            u = (t - times[k - 1]) / (times[k] - times[k - 1]) if times[k] > times[k - 1] else 1.0
            return _de_casteljau([pts[k - 1][1], *pts[k][2], pts[k][1]], u)
    return list(pts[-1][1])


@pytest.fixture(scope="module")
def exported() -> tuple[skyc.SkycShow, Json, bytes]:
    done = export_skyc(SHOW, title="six boats")
    with zipfile.ZipFile(io.BytesIO(done.raw)) as z:
        raw_json = json.loads(z.read("show.json"))
    assert done.max_error_m <= 0.01 and done.max_yaw_error_deg <= 0.5
    return done.show, raw_json, done.raw


def test_the_loader_accepts_it_and_it_says_what_it_is(exported: tuple[skyc.SkycShow, Json, bytes]) -> None:
    show, raw_json, raw = exported
    assert skyc.loader_problems(raw) == []
    assert raw_json["version"] == 1 and len(raw_json["swarm"]["drones"]) == 6
    assert raw_json["environment"]["location"]["orientation"] == 90.0  # X East, Y North: our ENU
    assert raw_json["meta"]["title"] == "six boats"
    names = [d["settings"]["name"] for d in raw_json["swarm"]["drones"]]
    assert names == SHOW.vessel_ids
    assert skyc.SkycShow.model_validate(raw_json) == show


def test_every_drone_follows_our_curve_within_a_centimetre(
    exported: tuple[skyc.SkycShow, Json, bytes],
) -> None:
    _, raw_json, _ = exported
    times = np.linspace(0, SHOW.header.duration_s, 1237)  # not on the sample grid
    for drone, vid in zip(raw_json["swarm"]["drones"], SHOW.vessel_ids, strict=True):
        traj = drone["settings"]["trajectory"]
        ours = SHOW.motion_at(vid, times)
        got = np.array([_position(traj, float(t)) for t in times])
        assert np.max(np.hypot(got[:, 0] - ours["x_m"], got[:, 1] - ours["y_m"])) <= 0.01
        assert np.all(got[:, 2] == 0)  # on the water
        assert drone["settings"]["home"][:2] == pytest.approx([ours["x_m"][0], ours["y_m"][0]], abs=1e-4)
        assert len(traj["points"]) < SHOW.header.samples(SHOW.header.motion_rate_hz) / 2  # fitted, not copied


def test_lights_and_yaw_play_back_as_the_show(exported: tuple[skyc.SkycShow, Json, bytes]) -> None:
    show, _, _ = exported
    h = SHOW.header
    for drone, vid in zip(show.swarm.drones, SHOW.vessel_ids, strict=True):
        lights = SHOW.light_samples(vid)
        t = (np.arange(len(lights)) + 0.5) / h.light_rate_hz
        assert drone.settings.lights is not None
        played = skyc.colors_at(skyc.decode_lights(drone.settings.lights.bytecode()), t)
        assert np.array_equal(played, light_colors(lights, "waterline").astype(float))
        assert drone.settings.yaw_control is not None
        sp = np.array(drone.settings.yaw_control.setpoints)
        dense = np.linspace(0, h.duration_s, 997)
        heading = np.degrees(SHOW.motion_at(vid, dense)["heading_rad"])
        assert np.max(np.abs(np.interp(dense, sp[:, 0], sp[:, 1]) - heading)) <= 0.5


def test_the_brightest_zone_is_the_one_with_the_most_light() -> None:
    rgbi = np.array([[[10, 0, 0, 255], [0, 200, 0, 255], [0, 0, 255, 100]]], dtype=np.uint8)
    assert light_colors(rgbi, "brightest").tolist() == [[0, 200, 0]]
    assert light_colors(rgbi, "submersible").tolist() == [[0, 0, 100]]  # intensity applied


@st.composite
def hermite_data(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = draw(st.integers(3, 120))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    still = draw(st.booleans())
    v = np.zeros((n, 2)) if still else np.cumsum(rng.normal(0, 0.05, (n, 2)), axis=0)
    p = np.cumsum(v * 0.1, axis=0) + rng.normal(0, 0.002, (n, 2))
    return np.arange(n) / 10.0, p, v


@given(hermite_data(), st.sampled_from([0.001, 0.01, 0.05]))
@settings(max_examples=60, deadline=None)
def test_a_fit_passes_through_its_knots_and_stays_within_tolerance(
    data: tuple[np.ndarray, np.ndarray, np.ndarray], tol: float
) -> None:
    t, p, v = data
    traj = fit_trajectory(t, p, v, tol)
    keys = np.array([pt.t_s for pt in traj.points])
    assert keys[0] == t[0] and keys[-1] == pytest.approx(t[-1])
    at = np.concatenate([t, (t[1:] + t[:-1]) / 2])
    # the Hermite curve itself at the knots and half-knots
    want = np.concatenate([p, (p[1:] + p[:-1]) / 2 + (v[:-1] - v[1:]) * 0.1 / 8])
    got = traj.positions_at(at)[:, :2]
    assert np.max(np.hypot(*(got - want).T)) <= tol + 1e-4  # + the 0.01 mm rounding of coordinates


def test_one_hermite_segment_is_exactly_one_bezier() -> None:
    p0, p1, v0, v1, dt = (
        np.array([0.0, 0]),
        np.array([1.0, 0.5]),
        np.array([0.3, -1]),
        np.array([2.0, 1]),
        0.7,
    )
    u = np.linspace(0, 1, 11)
    h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
    hermite = np.outer(h00, p0) + np.outer(h10 * dt, v0) + np.outer(h01, p1) + np.outer(h11 * dt, v1)
    bez = skyc.bezier(np.array([p0, p0 + v0 * dt / 3, p1 - v1 * dt / 3, p1]), u)
    assert np.allclose(bez, hermite, atol=1e-12)


def test_the_music_goes_in_as_mp3_and_the_file_points_to_it(tmp_path: Path) -> None:
    wav = write_click_track(tmp_path / "song.wav", fmt="WAV", duration_s=3.0, stereo=False)
    mp3 = mp3_of(wav)
    assert mp3[:3] == b"ID3" or mp3[0] == 0xFF
    done = export_skyc(SHOW, audio_mp3=mp3, audio_filename="song.wav", audio_start_s=2.5)
    assert skyc.loader_problems(done.raw) == []
    with zipfile.ZipFile(io.BytesIO(done.raw)) as z:
        spec = json.loads(z.read("show.json"))
        assert z.read(spec["media"]["audio"]["data"]["$ref"]) == mp3
    want = {"data": {"$ref": "media/music.mp3"}, "filename": "song.wav", "mediaType": "audio/mpeg"}
    assert spec["media"]["audio"] == {**want, "startTime": 2.5}


def test_bad_input_is_refused_with_the_reason(tmp_path: Path) -> None:
    with pytest.raises(SkycExportError, match="tolerance"):
        export_skyc(SHOW, tolerance_m=0.0)
    with pytest.raises(SkycExportError, match="tolerance"):
        export_skyc(SHOW, tolerance_m=math.inf)
    junk = tmp_path / "noise.ogg"
    junk.write_bytes(b"\x00" * 1000)
    with pytest.raises(AudioAssetError, match="cannot encode"):
        mp3_of(junk)
    with pytest.raises(AudioAssetError, match="no such file"):
        mp3_of(tmp_path / "missing.wav")


def test_the_music_is_encoded_under_the_codec_caps(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The MP3 encode runs ffmpeg on the show store's bytes under `wow_kit.confined`'s caps: at 16 MB of
    address space it cannot run, and the refusal is the music's, not a crash."""
    from wow_kit import confined

    wav = write_click_track(tmp_path / "song.wav", fmt="WAV", duration_s=3.0, stereo=False)
    monkeypatch.setattr(confined, "MEMORY_BYTES", 16 << 20)
    with pytest.raises(AudioAssetError, match="cannot encode"):
        mp3_of(wav)
