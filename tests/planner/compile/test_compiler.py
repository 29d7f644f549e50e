"""The compiler as a whole: the example project, determinism, and incremental = full after any edit."""

from __future__ import annotations

import hashlib
import io
import uuid

import numpy as np
import pytest
import soundfile as sf
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from wow_audio import documents
from wow_audio.analysis.pipeline import analyze
from wow_audio.synth import click_track
from wow_planner.compile.audio import AudioContext
from wow_planner.compile.compiler import Compiler
from wow_planner.example import example_project
from wow_proto.project import Project
from wow_proto.show_codec import decode_show, encode_show
from wow_proto.show_sampler import Show

from tests.support.projects import beats_audio, clip, project


@pytest.fixture(scope="module")
def example() -> tuple[Project, AudioContext]:
    y = click_track(180.0, sr=22050, stereo=False, second_half_pad=True)
    buf = io.BytesIO()
    sf.write(buf, y, 22050, format="WAV", subtype="PCM_16")
    audio_id = hashlib.sha256(buf.getvalue()).hexdigest()
    analysis = documents.analysis(audio_id, analyze(y, 22050))
    return example_project(audio_id), AudioContext.from_analysis(analysis)


def test_the_example_uses_everything_and_validates(example: tuple[Project, AudioContext]) -> None:
    proj, audio = example
    tracks = proj.tracks
    assert {c.params.effect.kind for c in tracks.light} == {
        "solid",
        "fade",
        "gradient",
        "rainbow",
        "strobe",
        "pulse",
        "sparkle",
    }
    assert {c.params.mode for c in tracks.transition} == {"lsap", "manual", "scp"}
    assert {c.params.mode for c in tracks.jet} == {"on", "off", "pulse"}
    assert {c.params.pattern.kind for c in tracks.intensity} == {"envelope", "jumping", "flash"}
    stages = {s.kind for c in tracks.intensity for s in c.params.chain}
    assert stages == {"gain", "clamp", "gamma", "smooth", "gate", "invert", "curve"}
    result = Compiler().compile(proj, audio)
    assert result.report.ok, result.report.violations[:3]
    assert (
        result.report.min_separation_m is not None
        and result.report.min_separation_m > proj.fleet.separation_m
    )
    show = Show.from_bytes(encode_show(result.show))
    assert show.header.vessel_ids[0] == "vessel-01" and show.header.duration_s == 180.0


def test_compiles_are_byte_identical(example: tuple[Project, AudioContext]) -> None:
    proj, audio = example
    a = encode_show(Compiler().compile(proj, audio).show)
    b = encode_show(Compiler().compile(proj, audio).show)
    assert a == b
    assert decode_show(a).header.content_hash == decode_show(b).header.content_hash


def test_audio_reactive_motion_follows_the_music() -> None:
    audio = beats_audio([1.0 + 0.5 * k for k in range(30)])
    breathe = clip(
        "b",
        0,
        20,
        {
            "shape": {"kind": "circle"},
            "scale_m": 10.0,
            "modulators": [
                {
                    "target": "scale",
                    "depth": 4.0,
                    "source": {"kind": "feature", "feature": "rms"},
                    "smoothing_s": 0.2,
                }
            ],
        },
    )
    step = clip(
        "s",
        0,
        20,
        {
            "shape": {"kind": "circle"},
            "scale_m": 10.0,
            "modulators": [
                {
                    "target": "rotation",
                    "depth": 0.05,
                    "source": {"kind": "trigger", "trigger": "beats"},
                    "smoothing_s": 0.1,
                }
            ],
        },
    )
    plan = Compiler().render(project(6, motion=[breathe]), audio).plan
    radius = np.hypot(*(plan.pos_m[0] - plan.pos_m.mean(axis=0)).T)
    assert radius[190] > radius[10] + 1.5  # RMS rises over the clip, and so does the ring
    plan = Compiler().render(project(6, motion=[step]), audio).plan
    angle = np.unwrap(np.arctan2(plan.pos_m[0, :, 1], plan.pos_m[0, :, 0]))
    assert angle[195] - angle[5] == pytest.approx(0.05 * 29, abs=0.1)  # 29 beats passed


EDITS = st.sampled_from(["move", "recolor", "mute", "delete", "jet", "intensity", "motion", "add"])


def _edit(proj: Project, kind: str, k: int) -> Project:
    doc = proj.model_dump(mode="json")
    tr = doc["tracks"]
    light = tr["light"][k % len(tr["light"])]
    match kind:
        case "move":
            light["start_s"] = max(0.0, light["start_s"] - 3.0)
        case "recolor":
            light["params"]["effect"] = {"kind": "solid", "color": f"#{(k * 40) % 256:02x}80ff"}
        case "mute":
            light["muted"] = not light["muted"]
        case "delete":
            tr["light"].remove(light)
        case "jet":
            tr["jet"][k % len(tr["jet"])]["params"]["height_m"] = 1.0 + k % 5
        case "intensity":
            tr["intensity"][k % len(tr["intensity"])]["start_s"] += 1.0
        case "motion":
            tr["motion"][0]["params"]["scale_m"] += 1.0
        case "add":
            tr["light"].append(
                clip(
                    f"added-{k}-{uuid.uuid4()}",
                    5.0 + k,
                    4.0,
                    {"effect": {"kind": "strobe", "rate_hz": 6.0}},
                    layer=3,
                )
            )
    return Project.model_validate(doc)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(EDITS, st.integers(0, 7)), min_size=1, max_size=4))
def test_incremental_compile_equals_a_full_compile(edits: list[tuple[str, int]]) -> None:
    """Whatever sequence of edits, the incremental result is byte for byte what a fresh compile gives."""
    audio = beats_audio([0.5 * k for k in range(1, 60)], duration_s=30.0)
    proj = project(
        5,
        duration_s=30.0,
        light=[
            clip("a", 0, 12, {"effect": {"kind": "rainbow"}}),
            clip("b", 8, 10, {"effect": {"kind": "gradient", "by": "x"}}, layer=1),
            clip("c", 16, 14, {"effect": {"kind": "sparkle", "seed": 2}}),
        ],
        jet=[clip("j", 0, 30, {"mode": "pulse"})],
        intensity=[
            clip(
                "i",
                4,
                20,
                {
                    "target": "both",
                    "source": {"kind": "trigger", "trigger": "beats"},
                    "pattern": {"kind": "jumping"},
                    "chain": [{"kind": "smooth"}],
                },
            )
        ],
    )
    inc = Compiler()
    inc.compile(proj, audio)
    for kind, k in edits:
        if kind == "delete" and len(proj.tracks.light) == 1:
            continue
        proj = _edit(proj, kind, k)
        got = inc.compile(proj, audio)
        full = Compiler().compile(proj, audio, incremental=False)
        assert got.show.header.content_hash == full.show.header.content_hash, kind
    assert got.stats.clips_rendered <= 6


def test_one_edit_renders_one_clip_and_recomposites_only_its_span(
    example: tuple[Project, AudioContext],
) -> None:
    proj, audio = example
    c = Compiler()
    c.compile(proj, audio)
    doc = proj.model_dump(mode="json")
    doc["tracks"]["light"][0]["params"]["effect"]["color"] = "#00ff00"
    r = c.compile(Project.model_validate(doc), audio)
    assert r.stats.clips_rendered == 1 and r.stats.motion_cached
    assert r.stats.recomposited_s == pytest.approx(doc["tracks"]["light"][0]["duration_s"], abs=0.1)
