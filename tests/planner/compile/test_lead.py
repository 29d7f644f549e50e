"""Effects peak on the beat the audience hears: the show commands each actuator its lead time early, the
preview (the as-seen render) keeps the beat, and the artist's grid drives beat triggers."""

from __future__ import annotations

import numpy as np
import pytest
from wow_planner.compile.audio import AudioContext
from wow_planner.compile.compiler import JET_HZ, LIGHT_HZ, Compiler
from wow_planner.compile.lead import SPEED_OF_SOUND_MPS, advance_jet, jet_lead_s
from wow_proto.audio import AudioAnalysis, RhythmSection
from wow_proto.clips import TriggerSource
from wow_proto.examples import audio_analysis
from wow_proto.grid import GridMap, GridSegment
from wow_proto.project import EffectTiming, Project
from wow_proto.show_codec import unpack

from tests.support.projects import beats_audio, clip, project

AUDIO = beats_audio([1.0, 2.0, 3.0, 4.0])
BEAT_S = 10.0


def _with_timing(p: Project, timing: EffectTiming) -> Project:
    return p.model_copy(update={"fleet": p.fleet.model_copy(update={"effects": timing})})


def _first(values: np.ndarray, rate_hz: float, above: float) -> float:
    return float(np.flatnonzero(values > above)[0]) / rate_hz


def test_the_jet_is_commanded_its_rise_time_early_and_seen_on_the_beat() -> None:
    p = project(2, 20.0, jet=[clip("j", BEAT_S, 3.0, {"mode": "on", "height_m": 4.0})])
    result = Compiler().compile(p, AUDIO)
    seen = Compiler().render(p, AUDIO).heights_m[:, 0]
    sent = np.asarray(unpack(result.show.vessels[0].jet_height_m), dtype=np.float64)
    rise_at_4m = float(np.interp(4.0, p.fleet.effects.jet.heights_m, p.fleet.effects.jet.rise_s))
    # The render starts the column on the beat; the show sends it so early that, after the water's rise,
    # the column stands at its 4 m on the beat.
    assert _first(seen, JET_HZ, 0.01) == pytest.approx(BEAT_S, abs=1 / JET_HZ)
    assert _first(sent, JET_HZ, 3.9) + rise_at_4m == pytest.approx(BEAT_S, abs=0.25)
    valve = np.asarray(unpack(result.show.vessels[0].jet_on), dtype=bool)
    assert _first(valve.astype(float), JET_HZ, 0.5) < BEAT_S - 0.5


def test_lights_lead_by_their_latency_minus_the_sound_delay() -> None:
    light = [clip("l", BEAT_S, 2.0, {"effect": {"kind": "solid", "color": "#ffffff"}})]
    base = project(2, 20.0, light=light)
    far = _with_timing(base, EffectTiming(light_latency_s=0.08, audience_from_speakers_m=171.5))
    rgbi = np.asarray(unpack(Compiler().compile(far, AUDIO).show.vessels[0].lights_rgbi))
    lit = rgbi.reshape(len(rgbi), -1).max(axis=1)
    # The audience hears the beat 0.5 s late, so the light is sent 0.5 − 0.08 s after the show's beat.
    expected = BEAT_S + 171.5 / SPEED_OF_SOUND_MPS - 0.08
    assert _first(lit, LIGHT_HZ, 0) == pytest.approx(expected, abs=1 / LIGHT_HZ)


def test_a_nozzle_calibration_is_per_vessel() -> None:
    cal = EffectTiming().jet.model_copy(update={"rise_s": [0.0, 2.0, 2.0, 2.0, 2.0]})
    p = _with_timing(
        project(2, 20.0, jet=[clip("j", BEAT_S, 3.0, {"mode": "on", "height_m": 4.0})]),
        EffectTiming(nozzles={"vessel-02": cal}),
    )
    tracks = Compiler().compile(p, AUDIO).show.vessels
    starts = [_first(np.asarray(unpack(t.jet_height_m)), JET_HZ, 0.01) for t in tracks]
    assert starts[1] < starts[0] - 0.7


def test_advance_keeps_command_times_in_order() -> None:
    h = np.array([0, 0, 6, 6, 0.5, 0.5, 6, 6, 0, 0], dtype=np.float64)
    lead = jet_lead_s(EffectTiming().jet, h, EffectTiming())
    cmd, _valve = advance_jet(h, h > 0, 10.0, lead)
    assert np.all(np.isfinite(cmd)) and cmd.min() >= 0.0 and cmd.max() <= 6.0


def test_beat_triggers_follow_the_artists_grid() -> None:
    analysis: AudioAnalysis = audio_analysis()
    grid = GridMap(segments=[GridSegment(start_s=0.25, tempo_bpm=60.0, beats_per_bar=3)])
    ctx = AudioContext.from_analysis(analysis, offset_s=2.0, grid=grid)
    n = int(analysis.duration_s - 0.25) + 1
    assert ctx.beats_s.tolist() == pytest.approx([2.25 + k for k in range(n)])
    assert ctx.downbeats_s.tolist() == pytest.approx([2.25 + 3 * k for k in range((n + 2) // 3)])
    plain = AudioContext.from_analysis(analysis, offset_s=2.0)
    assert plain.fingerprint != ctx.fingerprint  # a grid edit re-renders what reads beats


def test_the_preview_shows_the_column_at_height_on_the_beat() -> None:
    p = project(2, 20.0, jet=[clip("j", BEAT_S, 3.0, {"mode": "on", "height_m": 4.0})])
    heights, valve = Compiler().render(p, AUDIO).seen_jets()
    k = round(BEAT_S * JET_HZ)
    assert heights[k, 0] == pytest.approx(4.0, abs=0.05) and valve[k, 0]
    assert heights[k - 12, 0] < 0.5  # not up long before the beat either


def test_tatum_triggers_divide_each_beat_as_its_grid_or_its_analysis_says() -> None:
    analysis: AudioAnalysis = audio_analysis()  # beats at 0.5, 1.0 and 1.5 s
    plain = AudioContext.from_analysis(analysis, offset_s=2.0)
    assert plain.triggers(TriggerSource(trigger="tatums")).tolist() == pytest.approx(
        [2.5, 2.75, 3.0, 3.25, 3.5]
    )
    told = analysis.beats.model_copy(
        update={"sections": [RhythmSection(start_s=0, end_s=2, tempo_bpm=120, beats_per_bar=3, confidence=1,
                                           subdivision=3)]}
    )  # fmt: skip
    jig = AudioContext.from_analysis(analysis.model_copy(update={"beats": told}), offset_s=2.0)
    assert jig.triggers(TriggerSource(trigger="tatums")).tolist() == pytest.approx(
        [2.5, 2.5 + 1 / 6, 2.5 + 2 / 6, 3.0, 3.0 + 1 / 6, 3.0 + 2 / 6, 3.5]
    )
    grid = GridMap(
        segments=[GridSegment(start_s=0.0, tempo_bpm=60, beats_per_bar=2, beat_unit=8, subdivision=3)]
    )
    gridded = AudioContext.from_analysis(analysis, grid=grid)
    assert gridded.triggers(TriggerSource(trigger="tatums")).tolist() == pytest.approx(
        [0.0, 1 / 3, 2 / 3, 1.0, 4 / 3, 5 / 3, 2.0]
    )
