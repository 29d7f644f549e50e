"""`wow example`, `wow compile`, `wow show inspect`, `wow show export` end to end on the example project."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner
from wow_cli.main import app
from wow_proto.planner import CompileFileOutcome
from wow_proto.show_sampler import Show

runner = CliRunner()


@pytest.fixture(scope="module")
def compiled(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("example")
    assert runner.invoke(app, ["example", "--out", str(out)]).exit_code == 0
    res = runner.invoke(
        app,
        [
            "compile",
            str(out / "project.json"),
            "--audio",
            str(out / "audio.wav"),
            "-o",
            str(out / "s.wowshow"),
        ],
    )
    assert res.exit_code == 0, res.output
    assert "valid" in res.output and "INVALID" not in res.output
    again = ["compile", str(out / "project.json"), "--audio", str(out / "audio.wav")]
    as_json = runner.invoke(app, [*again, "-o", str(out / "s2.wowshow"), "--json"])
    assert as_json.exit_code == 0
    (out / "report.json").write_text(as_json.output)
    return out


def test_inspect_reports_the_figures_compile_reports(compiled: Path) -> None:
    res = runner.invoke(app, ["show", "inspect", str(compiled / "s.wowshow"), "--json"])
    assert res.exit_code == 0, res.output
    report = json.loads(res.output)
    figures = report["figures"]
    assert report["ok"] and report["header"]["duration_s"] == 180.0 and len(figures["per_vessel"]) == 12
    v = figures["per_vessel"][0]
    assert 0 < v["max_speed_mps"] <= 0.8 and v["min_separation_m"] > 0.75
    outcome = CompileFileOutcome.model_validate_json((compiled / "report.json").read_text())
    compiled_report = json.loads(outcome.report.model_dump_json())
    for key in ("max_speed_mps", "max_accel_mps2", "min_separation_m", "max_thrust_ratio"):
        assert figures[key] == pytest.approx(compiled_report["figures"][key], rel=1e-4), key  # float32 file


def test_compile_json_names_the_file_it_wrote(compiled: Path) -> None:
    outcome = CompileFileOutcome.model_validate_json((compiled / "report.json").read_text())
    written = compiled / "s2.wowshow"
    assert outcome.path == str(written.resolve())
    assert outcome.size_bytes == written.stat().st_size
    assert outcome.content_hash == Show.from_bytes(written.read_bytes()).header.content_hash
    assert outcome.vessels == 12 and outcome.duration_s == 180.0 and outcome.report.ok


def test_an_invalid_show_stops_compile_inspect_and_sim(tmp_path: Path, compiled: Path) -> None:
    doc = json.loads((compiled / "project.json").read_text())
    doc["fleet"]["vessel_count"] = 24  # the example's 24-vessel variant: hulls come too close
    (tmp_path / "p.json").write_text(json.dumps(doc))
    args = ["compile", str(tmp_path / "p.json"), "--audio", str(compiled / "audio.wav")]
    text = runner.invoke(app, [*args, "-o", str(tmp_path / "bad.wowshow")])
    assert text.exit_code == 2 and "INVALID" in text.output and "separation" in text.output
    as_json = runner.invoke(app, [*args, "-o", str(tmp_path / "bad.wowshow"), "--json"])
    assert as_json.exit_code == 2 and json.loads(as_json.output)["report"]["ok"] is False
    inspected = runner.invoke(app, ["show", "inspect", str(tmp_path / "bad.wowshow")])
    assert inspected.exit_code == 2 and "separation" in inspected.output
    sim = ["sim", "--vessels", "1", "--duration", "2", "--show", str(tmp_path / "bad.wowshow")]
    refused = runner.invoke(app, sim)
    assert refused.exit_code == 2


def test_export_writes_one_csv_per_vessel(compiled: Path) -> None:
    res = runner.invoke(app, ["show", "export", str(compiled / "s.wowshow"), "--csv", str(compiled / "csv")])
    assert res.exit_code == 0
    with (compiled / "csv" / "vessel-03.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert (
        rows[0][:4] == ["t_s", "x_m", "y_m", "heading_rad"] and rows[0][-1] == "jet_m" and len(rows[0]) == 14
    )
    assert len(rows) == 1 + 1801
    show = Show.from_bytes((compiled / "s.wowshow").read_bytes())
    assert float(rows[101][1]) == pytest.approx(show.state_at("vessel-03", 10.0).x_m, abs=1e-3)


def test_bad_files_are_refused_cleanly(tmp_path: Path) -> None:
    bad = tmp_path / "bad.wowshow"
    bad.write_bytes(b"not a show")
    res = runner.invoke(app, ["show", "inspect", str(bad)])
    assert res.exit_code == 2 and "not a valid show file" in res.output
    doc = tmp_path / "p.json"
    doc.write_text('{"id": "x"}')
    assert runner.invoke(app, ["compile", str(doc)]).exit_code == 2


def test_export_writes_skyc_and_vviz_that_their_tools_read(compiled: Path) -> None:
    from wow_proto import skyc as skyc_format
    from wow_proto.vviz import VvizShow

    out_skyc, out_vviz = compiled / "s.skyc", compiled / "s.vviz"
    args = ["show", "export", str(compiled / "s.wowshow"), "--skyc", str(out_skyc), "--vviz", str(out_vviz)]
    res = runner.invoke(app, [*args, "--audio", str(compiled / "audio.wav"), "--zone", "brightest", "--json"])
    assert res.exit_code == 0, res.output
    report = json.loads(res.output)
    assert report["skyc"]["max_error_m"] <= 0.01 and report["skyc"]["segments"] > 0
    assert skyc_format.loader_problems(out_skyc.read_bytes()) == []
    vviz = VvizShow.model_validate_json(out_vviz.read_bytes())
    show = Show.from_bytes((compiled / "s.wowshow").read_bytes())
    assert len(vviz.performances) == len(show.vessel_ids) and report["vviz"]["steps"] > 0
    text = runner.invoke(app, args)
    assert text.exit_code == 0 and "skyc: path" in text.output and "vviz: path" in text.output


def test_export_refuses_what_it_cannot_do(compiled: Path, tmp_path: Path) -> None:
    show = str(compiled / "s.wowshow")
    nothing = runner.invoke(app, ["show", "export", show])
    assert nothing.exit_code == 2 and "nothing to export" in nothing.output
    zone = runner.invoke(app, ["show", "export", show, "--skyc", str(tmp_path / "a.skyc"), "--zone", "deck"])
    assert zone.exit_code == 2 and "--zone" in zone.output
    tight = runner.invoke(
        app, ["show", "export", show, "--skyc", str(tmp_path / "b.skyc"), "--tolerance-m", "0"]
    )
    assert tight.exit_code == 2 and "tolerance" in tight.output
    noise = tmp_path / "noise.mp4"
    noise.write_bytes(b"\x01" * 64)
    bad_audio = runner.invoke(
        app, ["show", "export", show, "--skyc", str(tmp_path / "c.skyc"), "--audio", str(noise)]
    )
    assert bad_audio.exit_code == 2 and "MP3" in bad_audio.output
    assert not (tmp_path / "c.skyc").exists()


def test_a_skyc_we_wrote_imports_and_compiles_again_with_its_music(compiled: Path) -> None:
    from wow_proto.planner import ImportFileOutcome

    skyc_file = compiled / "round.skyc"
    export = ["show", "export", str(compiled / "s.wowshow"), "--skyc", str(skyc_file)]
    assert runner.invoke(app, [*export, "--audio", str(compiled / "audio.wav")]).exit_code == 0
    res = runner.invoke(app, ["import", "skyc", str(skyc_file), "-o", str(compiled / "round.json"), "--json"])
    assert res.exit_code == 0, res.output
    outcome = ImportFileOutcome.model_validate_json(res.output)
    show = Show.from_bytes((compiled / "s.wowshow").read_bytes())
    assert outcome.vessels == len(show.vessel_ids) and outcome.music is not None
    back = runner.invoke(
        app, ["compile", outcome.project, "--audio", outcome.music, "-o", str(compiled / "round.wowshow")]
    )
    assert back.exit_code == 0 and "valid" in back.output and "INVALID" not in back.output, back.output


def test_import_refuses_bad_files_with_the_reason(tmp_path: Path) -> None:
    bad = tmp_path / "bad.skyc"
    bad.write_bytes(b"PK not really")
    res = runner.invoke(app, ["import", "skyc", str(bad)])
    assert res.exit_code == 1 and "not a ZIP" in res.output
    (tmp_path / "csv").mkdir()
    (tmp_path / "csv" / "boat.csv").write_text("t,x,y\n0,0,0\n1,1,0\n1,2,0\n")
    res = runner.invoke(app, ["import", "csv", str(tmp_path / "csv")])
    assert res.exit_code == 1 and "times must increase" in res.output
    assert not (tmp_path / "csv" / "project.json").exists()
