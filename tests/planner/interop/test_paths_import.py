"""Formations from other tools as projects: .skyc and CSV in, our validation and compiler after."""

from __future__ import annotations

import base64
import io
import json
import math
import zipfile
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_planner.compile.audio import AudioContext
from wow_planner.compile.compiler import Compiler
from wow_planner.interop.paths_import import PathsImport, PathsImportError, import_csv, import_skyc
from wow_planner.interop.skyc_export import export_skyc
from wow_planner.motion.formation import path_positions, sample_formation
from wow_planner.motion.shapes import ShapeError
from wow_proto.clips import MotionParams, PathsShape, VesselPath
from wow_proto.show_codec import encode_show
from wow_proto.show_sampler import Show
from wow_vessel.sim import testshow

from tests.support.skyc import skyc_zip

SHOW = Show.from_bytes(testshow.build(6))
Json = dict[str, Any]


def _drone(points: list[Any], **settings: Any) -> Json:
    return {"type": "generic", "settings": {"trajectory": {"version": 1, "points": points}, **settings}}


def _skybrush_like() -> Json:
    """Laid out as Skybrush Studio writes a show (and as its loader's test fixture is): a drone with a
    takeoff time, cubic segments, a height, a light program and yaw; cameras; no location."""
    lights = base64.b64encode(bytes([7, 50, 0])).decode()  # white for 50 frames, end
    return {
        "version": 1,
        "swarm": {
            "drones": [
                _drone(
                    [[0, [1.0, 2.0, 0.0], []], [10, [6.0, 2.0, 3.0], [[2.0, 2.0, 1.0], [5.0, 2.0, 3.0]]]],
                    lights={"version": 1, "data": lights},
                    yawControl={"version": 1, "setpoints": [[0, 42], [10, 42]]},
                ),
                _drone([[0, [1.0, 5.0, 0.0]], [10, [6.0, 5.0, 3.0]]]),
            ]
        },
        "environment": {"cameras": [{"name": "Shore", "position": [0, -20, 2]}]},
        "meta": {"title": "two drones"},
    }


def _compiled(project: Any) -> Show:
    result = Compiler().compile(project, AudioContext.silence())
    assert result.report.ok, result.report.violations[:3]
    return Show.from_bytes(encode_show(result.show))


def _max_error(a: Show, b: Show, times: Any) -> tuple[float, float]:
    pos, head = 0.0, 0.0
    for va, vb in zip(a.vessel_ids, b.vessel_ids, strict=True):
        ma, mb = a.motion_at(va, times), b.motion_at(vb, times)
        pos = max(pos, float(np.max(np.hypot(ma["x_m"] - mb["x_m"], ma["y_m"] - mb["y_m"]))))
        dh = np.remainder(ma["heading_rad"] - mb["heading_rad"] + math.pi, 2 * math.pi) - math.pi
        head = max(head, math.degrees(float(np.max(np.abs(dh)))))
    return pos, head


def test_our_show_comes_back_from_skyc_at_the_same_positions() -> None:
    done = import_skyc(export_skyc(SHOW, title="six boats").raw, "six.skyc")
    assert done.project.fleet.vessel_count == 6 and done.project.duration_s == SHOW.header.duration_s
    back = _compiled(done.project)
    pos, head = _max_error(SHOW, back, np.arange(0.0, SHOW.header.duration_s, 0.05))
    assert pos <= 0.02 and head <= 1.0  # the 1 cm / 0.5° fit, then 5 Hz keys through a cubic spline


def test_our_csv_export_comes_back_at_the_same_positions(tmp_path: Any) -> None:
    from typer.testing import CliRunner
    from wow_cli.main import app

    show_file = tmp_path / "six.wowshow"
    show_file.write_bytes(testshow.build(6))
    assert (
        CliRunner().invoke(app, ["show", "export", str(show_file), "--csv", str(tmp_path / "csv")]).exit_code
        == 0
    )
    files = {p.name: p.read_text() for p in (tmp_path / "csv").glob("*.csv")}
    back = _compiled(import_csv(files).project)
    pos, head = _max_error(SHOW, back, np.arange(0.0, SHOW.header.duration_s, 0.05))
    assert pos <= 0.01 and head <= 0.5


def test_a_skybrush_show_imports_in_its_own_frame() -> None:
    done = import_skyc(skyc_zip(_skybrush_like()), "two.skyc")
    p = done.project
    assert p.fleet.vessel_count == 2 and p.duration_s == 10.0
    shape = p.tracks.motion[0].params.shape
    assert isinstance(shape, PathsShape) and shape.source == "two.skyc"
    f = sample_formation(p.tracks.motion[0].params, 2, np.array([0.0, 10.0]))
    assert f.pos_m[0, 0] == pytest.approx([1.0, 2.0]) and f.pos_m[0, 1] == pytest.approx([6.0, 2.0])
    assert f.pos_m[1, 1] == pytest.approx([6.0, 5.0])
    assert f.heading_rad[0, 0] == pytest.approx(math.radians(42), abs=1e-4)  # no location: yaw is heading
    assert any("heights dropped" in n for n in done.notes) and any("light" in n for n in done.notes)


def test_a_located_show_turns_into_east_north() -> None:
    spec = _skybrush_like()
    spec["environment"]["location"] = {"origin": [47.0, 8.0, 400.0], "orientation": 0}  # X points North
    p = import_skyc(skyc_zip(spec)).project
    f = sample_formation(p.tracks.motion[0].params, 2, np.array([0.0]))
    assert f.pos_m[0, 0] == pytest.approx([-2.0, 1.0])  # X = North, Y = West
    assert f.heading_rad[0, 0] == pytest.approx(math.radians(42 + 90), abs=1e-4)
    assert p.fleet.origin.lat_deg == 47.0 and p.fleet.origin.lon_deg == 8.0


def test_music_in_the_file_comes_out_beside_the_project() -> None:
    spec = _skybrush_like()
    spec["media"] = {"audio": {"data": {"$ref": "media/song.mp3"}, "mediaType": "audio/mpeg"}}
    done = import_skyc(skyc_zip(spec, {"media/song.mp3": b"ID3fake"}))
    assert done.music == ("song.mp3", b"ID3fake")


@pytest.mark.parametrize(
    ("spec", "reason"),
    [
        ({"version": 1, "swarm": {"drones": [{"settings": {}}]}}, "no trajectory"),
        ({"version": 2, "swarm": {"drones": [_drone([[0, [0, 0, 0]]])]}}, "version 1"),
        ({"version": 1, "swarm": {"drones": []}}, "no drones"),
        ({"version": 1, "swarm": {"drones": [_drone([[5, [0, 0, 0]], [1, [1, 0, 0]]])]}}, "backwards"),
        ({"version": 1, "swarm": {"drones": [_drone([[0, [0, "x", 0]]])]}}, "finite"),
        ({"version": 1, "swarm": {"drones": [_drone([[0, [0, 0, 0]], [9000, [1, 0, 0]]])]}}, "at most 7200"),
        ({"version": 1, "swarm": {"drones": [_drone([[0, [0, 0, 0]], [1, [1, 0, 0], [7.5]]])]}}, "finite"),
        ({"version": 1, "swarm": {"drones": [_drone([[0, [0, 0, 0]], [5, [0, 3e5, 0]]])]}}, r"reach 3e\+05"),
        (
            {
                "version": 1,
                "swarm": {"drones": [_drone([[0, [0, 0, 0]]])]},
                "media": {"audio": {"data": {"$ref": "a.mp3"}}},
            },
            "a.mp3 not in the file",
        ),
    ],
)
def test_files_that_break_the_format_are_refused_with_the_reason(spec: Json, reason: str) -> None:
    with pytest.raises(PathsImportError, match=reason):
        import_skyc(skyc_zip(spec))


def test_a_skyc_with_a_damaged_member_is_refused_with_its_name() -> None:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("show.json", json.dumps(_skybrush_like()))
    raw = bytearray(buf.getvalue())
    info = zipfile.ZipFile(io.BytesIO(bytes(raw))).getinfo("show.json")
    body = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    raw[body] = 0xFF  # show.json's deflate stream opens with a reserved block type: zlib.error, not a CRC
    with pytest.raises(PathsImportError, match=r"show\.json"):
        import_skyc(bytes(raw))


def test_a_show_json_nested_past_the_stack_is_refused() -> None:
    with pytest.raises(PathsImportError, match="nests too deeply"):
        import_skyc(skyc_zip(None, {"show.json": b"[" * 100_000 + b"]" * 100_000}, show_json=False))


_NUMBER = st.one_of(st.integers(-(10**6), 10**6), st.floats(allow_nan=False, allow_infinity=False))
_ANY = st.recursive(
    st.one_of(st.none(), st.booleans(), _NUMBER, st.text(max_size=4)),
    lambda inner: st.one_of(
        st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=4), inner, max_size=3)
    ),
    max_leaves=6,
)
_VEC = st.one_of(st.lists(_NUMBER, min_size=3, max_size=3), _ANY)
_POINT = st.one_of(st.tuples(_NUMBER, _VEC, st.lists(_VEC, max_size=2)).map(list), _ANY)


def _outcome(make: Callable[[], PathsImport]) -> tuple[PathsImport | None, str]:
    """The import, or the reason it was refused: any other exception fails the test."""
    try:
        return make(), ""
    except PathsImportError as exc:
        return None, str(exc)


@settings(max_examples=300, deadline=None)
@given(points=st.lists(_POINT, min_size=1, max_size=5), yaw=_ANY, name=_ANY)
def test_any_show_json_gives_a_project_or_a_reason(points: list[Any], yaw: Any, name: Any) -> None:
    """A control point that is a number, or a path a light-year out, used to raise TypeError or a
    project model's ValidationError (a 500 through the planner)."""
    spec = {"version": 1, "swarm": {"drones": [_drone(points, yawControl=yaw, name=name)]}}
    done, reason = _outcome(lambda: import_skyc(skyc_zip(spec)))
    assert (done is not None and done.project.fleet.vessel_count == 1) or reason


@settings(max_examples=300, deadline=None)
@given(st.lists(st.lists(st.one_of(_NUMBER.map(str), st.text(max_size=4)), max_size=4), max_size=6))
def test_any_csv_text_gives_a_project_or_a_reason(rows: list[list[str]]) -> None:
    """The csv module's own errors (a stray carriage return inside a field) used to escape as csv.Error."""
    text = "\n".join(",".join(r) for r in rows)
    done, reason = _outcome(lambda: import_csv({"boat.csv": text}))
    assert (done is not None and done.project.fleet.vessel_count == 1) or reason


def test_old_mac_line_ends_are_read_and_a_field_past_the_csv_limit_is_refused() -> None:
    done = import_csv({"boat.csv": "0,0,0\r10,5,0\r"})  # the csv module's own newline handling
    assert done.project.duration_s == 10.0
    with pytest.raises(PathsImportError, match=r"boat\.csv: not a CSV file the reader can split"):
        import_csv({"boat.csv": "0,0,0\n1,2," + "3" * 200_000})


def test_more_vehicles_than_the_fleet_and_non_zips_are_refused() -> None:
    with pytest.raises(PathsImportError, match="holds 2 vehicles; the fleet has 1"):
        import_skyc(skyc_zip(_skybrush_like()), max_vessels=1)
    with pytest.raises(PathsImportError, match="not a ZIP"):
        import_skyc(b"{}")
    with pytest.raises(PathsImportError, match=r"not a \.skyc file"):
        import_skyc(skyc_zip(None, {"readme.txt": b""}, show_json=False))


@pytest.mark.parametrize(
    ("text", "reason"),
    [
        ("t,x,y\n0,0,0\n2,1,0\n1,2,0\n", "line 4: time 1 s does not come after 2 s"),
        ("t,x,y\n", "no trajectory"),
        ("0,0\n", "expected t,x,y"),
        ("0,0,0\n1,nan,0\n", "finite"),
        ("0,0,0\n1,a,0\n", "not numbers"),
        ("time,east\n0,0\n", "must name t, x and y"),
        ("-1,0,0\n", "before the show starts"),
    ],
)
def test_bad_csv_is_refused_with_file_line_and_reason(text: str, reason: str) -> None:
    with pytest.raises(PathsImportError, match=reason):
        import_csv({"boat-1.csv": text, "boat-2.csv": "0,0,3\n10,5,3\n"})


def test_csv_files_become_vessels_in_name_order_with_or_without_a_header() -> None:
    files = {
        "b.csv": "0,0,3,0\n10,5,3,0\n",
        "a.csv": "# our own export\nt_s,x_m,y_m,heading_rad,jet_m\n0,0,0,1,2\n10,5,0,1,2\n",
    }
    p = import_csv(files).project
    f = sample_formation(p.tracks.motion[0].params, 2, np.array([10.0]))
    assert f.pos_m[0, 0] == pytest.approx([5.0, 0.0]) and f.pos_m[1, 0] == pytest.approx([5.0, 3.0])
    assert f.heading_rad[0, 0] == pytest.approx(1.0)
    with pytest.raises(PathsImportError, match="no CSV files"):
        import_csv({})


def test_a_path_clip_for_another_fleet_size_does_not_compile() -> None:
    params = MotionParams(shape=PathsShape(paths=[VesselPath(t_s=[0.0], x_m=[0.0], y_m=[0.0])]))
    with pytest.raises(ShapeError, match="1 paths for a fleet of 2"):
        sample_formation(params, 2, np.array([0.0]))


def test_a_path_refuses_keys_out_of_order() -> None:
    with pytest.raises(ValueError, match="must increase"):
        VesselPath(t_s=[0.0, 1.0, 1.0], x_m=[0.0] * 3, y_m=[0.0] * 3)
    with pytest.raises(ValueError, match="as many"):
        VesselPath(t_s=[0.0, 1.0], x_m=[0.0], y_m=[0.0, 1.0])


@settings(max_examples=40, deadline=None)
@given(
    gaps=st.lists(st.floats(0.05, 5.0), min_size=1, max_size=30),
    data=st.data(),
)
def test_a_path_passes_through_its_keys_and_holds_its_ends(gaps: list[float], data: st.DataObject) -> None:
    t = np.concatenate([[0.0], np.cumsum(gaps)])
    coords = st.floats(-100, 100, allow_nan=False)
    x = data.draw(st.lists(coords, min_size=len(t), max_size=len(t)))
    y = data.draw(st.lists(coords, min_size=len(t), max_size=len(t)))
    path = VesselPath(t_s=t.tolist(), x_m=x, y_m=y)
    at_keys = path_positions(path, t)
    assert np.allclose(at_keys, np.column_stack([x, y]), atol=1e-6)
    ends = path_positions(path, np.array([-5.0, t[-1] + 5.0]))
    assert np.allclose(ends, [[x[0], y[0]], [x[-1], y[-1]]], atol=1e-9)


def test_an_imported_skyc_show_flies_in_sitl() -> None:
    from wow_vessel.sim.fleet import SimSpec, run

    original = testshow.build(3)
    imported = import_skyc(export_skyc(Show.from_bytes(original), title="three").raw, "three.skyc")
    raw = encode_show(Compiler().compile(imported.project, AudioContext.silence()).show)
    spec = SimSpec(vessels=3, scenario="lake-moderate", duration_s=40.0)
    flown, reference = run(spec, raw), run(spec, original)
    assert flown.pos_rmse_m <= 0.03 and flown.pos_rmse_m <= reference.pos_rmse_m + 0.005
    assert flown.heading_rmse_deg <= reference.heading_rmse_deg + 0.3  # the import flies as the original
    assert (
        flown.min_separation_m is not None and flown.min_separation_m >= imported.project.fleet.separation_m
    )
