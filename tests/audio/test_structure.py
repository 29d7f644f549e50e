"""Sections: a boundary where the music changes, none on a loop or a drone, none shorter than the kernel,
on beats where the track has them and on a half-second grid where it does not."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_audio.analysis.pipeline import analyze
from wow_audio.analysis.structure import NOVELTY_MIN, boundary_units, novelty
from wow_audio.synth import click_track

SR_HZ = 22_050
F64 = npt.NDArray[np.float64]


def _blocks(lengths: list[int], dims: int, noise: float, seed: int) -> F64:
    """Unit features (dims, n): each block a random mean vector held for its length, plus Gaussian noise."""
    rng = np.random.default_rng(seed)
    x = np.hstack([np.tile(rng.normal(size=(dims, 1)), (1, n)) for n in lengths])
    return np.asarray(x + rng.normal(0.0, noise, x.shape), dtype=np.float64)


def _standardised(x: F64) -> F64:
    return np.asarray((x - x.mean(axis=1, keepdims=True)) / np.maximum(x.std(axis=1, keepdims=True), 1e-6))


def test_novelty_peaks_at_the_change_and_stays_low_on_a_repeated_pattern() -> None:
    half = 8
    two = _standardised(_blocks([40, 40], dims=6, noise=0.1, seed=1))
    peak = novelty(two, half)
    assert int(np.argmax(peak)) == 40
    assert peak[40] > 3 * NOVELTY_MIN
    # A pattern of four units repeated: every unit is like the one four before it, so no point is a change.
    rng = np.random.default_rng(2)
    bar = rng.normal(size=(6, 4))
    loop = np.tile(bar, (1, 20)) + rng.normal(0.0, 0.05, (6, 80))
    assert novelty(_standardised(loop), half).max() < NOVELTY_MIN


def test_novelty_is_zero_where_the_kernel_does_not_fit() -> None:
    x = _standardised(_blocks([30, 30], dims=4, noise=0.1, seed=3))
    out = novelty(x, 10)
    assert np.all(out[:10] == 0.0) and np.all(out[len(out) - 9 :] == 0.0)
    assert np.all(novelty(x[:, :15], 10) == 0.0)


@settings(max_examples=60, deadline=None)
@given(
    half=st.integers(4, 12),
    factors=st.lists(st.floats(2.0, 5.0), min_size=2, max_size=5),
    noise=st.floats(0.0, 0.3),
    seed=st.integers(0, 2**16),
)
def test_boundaries_are_the_block_changes_spaced_by_the_kernel(
    half: int, factors: list[float], noise: float, seed: int
) -> None:
    """Blocks of at least two kernel halves, each of its own features (25 of them, as chroma and MFCC
    give): every change is found within a unit, nothing else is, and every boundary is at least `half`
    units from the next and from either end."""
    lengths = [max(2 * half, round(f * half)) for f in factors]
    x = _blocks(lengths, dims=25, noise=noise, seed=seed)
    found = boundary_units(x, half)
    n = x.shape[1]
    assert np.all(np.diff(found) >= half)
    assert np.all((found >= half) & (found <= n - half))
    truth = np.cumsum(lengths)[:-1]
    assert len(found) == len(truth)
    assert np.all(np.abs(found - truth) <= 1)


@settings(max_examples=40, deadline=None)
@given(n=st.integers(0, 200), half=st.integers(4, 16), seed=st.integers(0, 2**16))
def test_noise_alone_never_makes_sections_closer_than_the_kernel(n: int, half: int, seed: int) -> None:
    x = np.random.default_rng(seed).normal(size=(12, n))
    found = boundary_units(x, half)
    assert np.all(np.diff(found) >= half)
    assert np.all((found >= half) & (found <= max(n - half, 0)))


def test_a_steady_loop_is_one_section() -> None:
    feats = analyze(click_track(90.0, sr=SR_HZ, stereo=False), SR_HZ)
    assert feats.sections_s.tolist() == [0.0]


def test_a_pad_entering_halfway_starts_the_second_section_there() -> None:
    feats = analyze(click_track(120.0, sr=SR_HZ, stereo=False, second_half_pad=True), SR_HZ)
    starts = feats.sections_s
    assert starts[0] == 0.0
    assert len(starts) == 2
    assert starts[1] == pytest.approx(60.0, abs=1.0)


def test_a_track_without_a_beat_is_cut_on_the_half_second_grid() -> None:
    """Thirty seconds of noise, then thirty of a held chord: no beat to cut on, and one boundary between."""
    rng = np.random.default_rng(4)
    t = np.arange(int(30.0 * SR_HZ)) / SR_HZ
    chord = sum(np.sin(2 * np.pi * f * t) for f in (261.6, 329.6, 392.0)) / 3.0
    y = np.concatenate([0.2 * rng.normal(size=t.size), 0.3 * chord]).astype(np.float32)
    feats = analyze(y, SR_HZ)
    starts = feats.sections_s
    assert len(starts) == 2
    assert starts[1] == pytest.approx(30.0, abs=0.5)
    assert starts[1] * 2 == pytest.approx(round(starts[1] * 2), abs=0.05)
