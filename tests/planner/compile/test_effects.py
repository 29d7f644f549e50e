"""Golden tests for every light, jet and intensity effect on small fleets, and beat-exact triggers."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from wow_planner.compile.compiler import JET_HZ, LIGHT_HZ, Compiler
from wow_planner.compile.envelope import attack_release, run_chain
from wow_proto.clips import (
    ClampStage,
    CurveStage,
    GainStage,
    GammaStage,
    GateStage,
    InvertStage,
    SmoothStage,
)

from tests.support.projects import beats_audio, clip, project

AUDIO = beats_audio([1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5])


def _lights(n: int = 4, **tracks: list[dict[str, Any]]) -> np.ndarray:
    r = Compiler().render(project(n, 20.0, **tracks), AUDIO)
    return r.lights  # (T, n, zone, rgbi)


def _at(t: float) -> int:
    return round(t * LIGHT_HZ)


def test_solid_paints_its_span_and_zones_only() -> None:
    out = _lights(
        light=[clip("red", 2, 4, {"effect": {"kind": "solid", "color": "#ff0000"}, "zones": ["waterline"]})]
    )
    assert out[_at(3), :, 1].tolist() == [[255, 0, 0, 255]] * 4
    assert out[_at(3), :, 0].max() == 0 and out[_at(3), :, 2].max() == 0
    assert out[_at(1.9)].max() == 0 and out[_at(6.1)].max() == 0


def test_fade_crossfades_linearly() -> None:
    out = _lights(
        light=[clip("f", 0, 10, {"effect": {"kind": "fade", "from_color": "#000000", "to_color": "#ffffff"}})]
    )
    assert out[_at(5), 0, 0, :3].tolist() == [128, 128, 128]
    assert out[_at(0), 0, 0, :3].tolist() == [0, 0, 0]


def test_gradients_by_index_and_by_x() -> None:
    colors = ["#ff0000", "#0000ff"]
    by_index = _lights(
        light=[clip("g", 0, 10, {"effect": {"kind": "gradient", "colors": colors, "by": "index"}})]
    )
    assert by_index[_at(1), 0, 0, :3].tolist() == [255, 0, 0] and by_index[_at(1), 3, 0, :3].tolist() == [
        0,
        0,
        255,
    ]
    by_x = _lights(light=[clip("g", 0, 10, {"effect": {"kind": "gradient", "colors": colors, "by": "x"}})])
    r = Compiler().render(project(4), AUDIO)
    x = r.plan.positions_at(np.array([1.0]))[0, :, 0]
    assert by_x[_at(1), int(np.argmin(x)), 0, :3].tolist() == [255, 0, 0]
    assert by_x[_at(1), int(np.argmax(x)), 0, :3].tolist() == [0, 0, 255]


def test_rainbow_spreads_hue_over_the_fleet_and_chases_in_time() -> None:
    out = _lights(light=[clip("r", 0, 10, {"effect": {"kind": "rainbow", "speed_hz": 0.5, "spread": 1.0}})])
    # Hue 0 is red; vessel 2 of 4 sits half a turn on (cyan); half a hue cycle later vessel 0 is cyan too.
    assert out[_at(0), 0, 0, :3].tolist() == [255, 0, 0]
    assert out[_at(0), 2, 0, :3].tolist() == [0, 255, 255]
    assert out[_at(1.0), 0, 0, :3].tolist() == [0, 255, 255]


def test_strobe_duty_and_rate() -> None:
    out = _lights(light=[clip("s", 0, 10, {"effect": {"kind": "strobe", "rate_hz": 5.0, "duty": 0.4}})])
    on = out[: _at(10), 0, 0, 3] > 0
    assert on.mean() == pytest.approx(0.4, abs=0.02)
    assert np.count_nonzero(np.diff(on.astype(int)) == 1) in (49, 50)


def test_pulse_swings_between_floor_and_full() -> None:
    out = _lights(light=[clip("p", 0, 10, {"effect": {"kind": "pulse", "rate_hz": 1.0, "floor": 0.2}})])
    level = out[: _at(10), 0, 0, 3] / 255
    assert level.max() == pytest.approx(1.0, abs=0.01) and level.min() == pytest.approx(0.2, abs=0.01)


def test_sparkle_density_and_reproducibility() -> None:
    params: dict[str, Any] = {"effect": {"kind": "sparkle", "density": 0.25, "rate_hz": 5.0, "seed": 3}}
    a = _lights(40, light=[clip("s", 0, 10, params)])
    b = _lights(40, light=[clip("s", 0, 10, params)])
    assert np.array_equal(a, b)
    assert (a[: _at(10), :, 0, 3] > 0).mean() == pytest.approx(0.25, abs=0.03)
    params["effect"]["seed"] = 4
    assert not np.array_equal(a, _lights(40, light=[clip("s", 0, 10, params)]))


def test_higher_layer_wins_and_muted_clips_vanish() -> None:
    low = clip("low", 0, 10, {"effect": {"kind": "solid", "color": "#ff0000"}})
    high = clip("high", 4, 2, {"effect": {"kind": "solid", "color": "#00ff00"}}, layer=2)
    out = _lights(light=[high, low])
    assert out[_at(5), 0, 0, :3].tolist() == [0, 255, 0] and out[_at(7), 0, 0, :3].tolist() == [255, 0, 0]
    out = _lights(light=[{**high, "muted": True}, low])
    assert out[_at(5), 0, 0, :3].tolist() == [255, 0, 0]


def test_animated_intensity_curve() -> None:
    curve = {"keyframes": [{"t_s": 0, "value": 0.0}, {"t_s": 10, "value": 1.0}]}
    out = _lights(light=[clip("c", 0, 10, {"effect": {"kind": "solid"}, "curves": {"intensity": curve}})])
    assert out[_at(5), 0, 0, 3] == 128


def test_jet_modes_and_the_slew_limit() -> None:
    jets = [
        clip("on", 0, 5, {"mode": "on", "height_m": 6.0}),
        clip("pulse", 5, 5, {"mode": "pulse", "height_m": 2.0, "pulse_rate_hz": 1.0, "pulse_duty": 0.5}),
        clip("off", 10, 5, {"mode": "off"}),
    ]
    r = Compiler().render(project(2, jet=jets), AUDIO)
    h, on = r.heights_m[:, 0], r.valve[:, 0]

    def k(t: float) -> int:
        return round(t * JET_HZ)

    # From a dry nozzle the column rises at 4 m/s: 0.4 m per 0.1 s sample, 6 m after 15 samples.
    assert on[k(1)] and h[k(1)] == pytest.approx(4.4)
    assert h[k(1.3)] < 6.0 and h[k(1.4)] == pytest.approx(6.0)
    assert on[k(5.2)] and not on[k(5.7)] and on[k(6.2)]
    assert not on[k(12)]
    assert np.max(np.abs(np.diff(r.heights_m, axis=0))) <= 4.0 / JET_HZ + 1e-9


def test_every_modulation_stage() -> None:
    t = np.arange(0, 2, 0.01)
    x = np.linspace(0, 1, len(t))[:, None]
    assert run_chain([GainStage(gain=2, offset=0.1)], x, t)[-1, 0] == pytest.approx(2.1)
    assert run_chain([ClampStage(min=0.2, max=0.5)], x, t)[[0, -1], 0].tolist() == [0.2, 0.5]
    assert run_chain([GammaStage(gamma=2)], x, t)[len(t) // 2, 0] == pytest.approx(x[len(t) // 2, 0] ** 2)
    assert run_chain([CurveStage(points=[(0, 1), (1, 0)])], x, t)[-1, 0] == pytest.approx(0)
    assert run_chain([InvertStage()], x, t)[0, 0] == pytest.approx(1)
    soft = run_chain([GateStage(threshold=0.5)], x, t)[:, 0]
    hard = run_chain([GateStage(threshold=0.5, hard=True)], x, t)[:, 0]
    assert soft[10] == 0 and soft[-1] == pytest.approx(1) and soft[150] == pytest.approx(x[150, 0])
    assert set(np.unique(hard)) == {0.0, 1.0}
    step = np.r_[np.zeros(50), np.ones(100), np.zeros(50)][:, None]
    y = run_chain([SmoothStage(attack_s=0.02, release_s=0.3)], step, t)[:, 0]
    assert y[60] > 0.95 and y[160] > 0.5  # quick up, slow down
    assert np.allclose(attack_release(step, t, 0, 0), step)


def test_jumping_fires_exactly_on_the_analysed_beats_in_sequence() -> None:
    params = {
        "source": {"kind": "trigger", "trigger": "beats"},
        "pattern": {"kind": "jumping", "decay_s": 0.2},
    }
    out = _lights(
        light=[clip("w", 0, 20, {"effect": {"kind": "solid"}})], intensity=[clip("j", 0, 20, params)]
    )
    level = out[:, :, 0, 3]
    for k, beat in enumerate(AUDIO.beats_s):
        vessel = k % 4
        at = int(np.floor(beat * LIGHT_HZ + 0.5))  # the nearest sample (a tie: the later), within 20 ms
        assert level[at, vessel] == 255, (beat, vessel)
        assert level[at - 1, vessel] < 255
    assert level[_at(0.9)].max() == 0  # nothing before the first beat


def test_flash_dims_before_each_trigger_and_snaps_back_on_it() -> None:
    params = {
        "source": {"kind": "trigger", "trigger": "beats"},
        "pattern": {"kind": "flash", "dim_depth": 0.8, "lead_s": 0.2},
    }
    out = _lights(
        light=[clip("w", 0, 20, {"effect": {"kind": "solid"}})], intensity=[clip("f", 0, 20, params)]
    )
    level = out[:, 0, 0, 3] / 255
    assert level[_at(0.5)] == pytest.approx(1.0)
    assert level[_at(1.0) - 1] == pytest.approx(1 - 0.8 * (1 - 0.04 / 0.2), abs=0.01)
    assert level[_at(1.0)] == pytest.approx(1.0)


def test_feature_envelope_and_band_peak_triggers() -> None:
    rms = {"source": {"kind": "feature", "feature": "rms"}}
    out = _lights(light=[clip("w", 0, 20, {"effect": {"kind": "solid"}})], intensity=[clip("e", 0, 20, rms)])
    assert out[_at(10), 0, 0, 3] == 128
    peaks = {
        "target": "jet",
        "source": {"kind": "trigger", "trigger": "band_peaks", "band": "bass", "height": 0.5},
        "pattern": {"kind": "jumping", "group_size": 4},
    }
    r = Compiler().render(
        project(4, jet=[clip("j", 0, 20, {"height_m": 3.0})], intensity=[clip("p", 0, 20, peaks)]), AUDIO
    )
    assert r.heights_m[round(1.0 * JET_HZ), 0] > r.heights_m[round(0.8 * JET_HZ), 0]
