"""The stored analysis: what is saved comes back, and one stored before a field existed still loads."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from wow_audio import results
from wow_audio.analysis.pipeline import Features
from wow_audio.documents import beat_grid
from wow_audio.rhythm import Section
from wow_proto.clips import BANDS_HZ


def _features() -> Features:
    n = 50
    f32 = np.linspace(0.0, 1.0, n, dtype=np.float32)
    f = Features(
        sample_rate_hz=22_050, duration_s=12.0, frame_times_s=np.linspace(0.0, 1.0, n), rms=f32,
        spectral_centroid_hz=f32, spectral_rolloff_hz=f32, zero_crossing_rate=f32, onset_envelope=f32,
        bands=dict.fromkeys(BANDS_HZ, f32),
    )  # fmt: skip
    f.beats_s = np.linspace(1.0, 10.6, 17)
    f.beat_positions = np.arange(len(f.beats_s)) % 2 + 1
    f.beats_per_bar = np.full(len(f.beats_s), 2)
    f.downbeats_s = f.beats_s[::2]
    f.rhythm_sections = [Section(0.0, 6.0, 100.0, 2, 0.8, 3), Section(6.0, 12.0, 100.0, 2, 0.7, 2)]
    return f


def test_the_sections_and_how_their_beats_divide_survive_a_save(tmp_path: Path) -> None:
    paths = results.Paths(tmp_path)
    results.save(paths, "a", _features(), [(np.zeros(4, np.float32), np.zeros(4, np.float32))])
    back = results.load(paths, "a")
    assert back.rhythm_sections == _features().rhythm_sections
    assert [s.subdivision for s in beat_grid(back).sections] == [3, 2]


def test_an_analysis_stored_before_the_division_was_told_divides_in_two(tmp_path: Path) -> None:
    paths = results.Paths(tmp_path)
    results.save(paths, "a", _features(), [(np.zeros(4, np.float32), np.zeros(4, np.float32))])
    with np.load(paths.features("a")) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["rhythm_sections"] = arrays["rhythm_sections"][:, :5]
    with paths.features("a").open("wb") as fh:
        np.savez(fh, **arrays)
    back = results.load(paths, "a")
    assert [(s.beats_per_bar, s.subdivision) for s in back.rhythm_sections] == [(2, 2), (2, 2)]
