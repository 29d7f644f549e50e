"""Pulse verdicts on signals with no pulse: noises and random clicks, the level test alone against ours.

`python -m bench.rhythm_pulse [--seeds N]` synthesises, per seed and duration (8, 20, 60 and 150 s), white,
pink, brown and gusting noise and random clicks (rain, applause, crackle) at 2, 5, 10 and 30 a second,
runs the default analysis on each, and prints each signal's network pulse evidence (`PulseEvidence`) and
how many the two verdicts take for music: the level test alone (the reference, as it shipped before) and
ours (level and periodicity). None of these signals has a beat, so every "steady" is an invented grid.

`--crops SPLIT ...` instead crops the music of the named splits (bench/rhythm.py) to 8 and 12 s, from its
first beat and 15 s later, and prints the periodicity of each crop that passes the level test: how a
threshold for short clips would treat short music.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from wow_audio.analysis.pipeline import mono_from_file
from wow_audio.rhythm import NET_MIN_BEAT_LEVEL, analyse_rhythm

from bench.common import machine
from bench.rhythm import split_tracks, use_weights
from bench.rhythm_set import Track

SR_HZ = 22_050
DURATIONS_S = (8, 20, 60, 150)
CLICK_RATES_HZ = (2, 5, 10, 30)


def _coloured(rng: np.random.Generator, n: int, exponent: float) -> np.ndarray:
    """Noise whose power falls as 1/f**exponent (1: pink), at an RMS of 0.1."""
    spec = np.fft.rfft(rng.normal(0.0, 1.0, n))
    f = np.fft.rfftfreq(n, 1.0 / SR_HZ)
    spec[1:] /= f[1:] ** (exponent / 2)
    x = np.fft.irfft(spec, n)
    return np.asarray(0.1 * x / x.std())


def _clicks(rng: np.random.Generator, n: int, rate_hz: float) -> np.ndarray:
    """Decaying clicks at Poisson instants (a mean rate_hz a second) over a faint hiss."""
    impulses = np.where(rng.random(n) < rate_hz / SR_HZ, rng.normal(0.0, 0.5, n), 0.0)
    decay = np.exp(-np.arange(300) / 40.0)
    return np.convolve(impulses, decay, "same") + 0.01 * rng.normal(0.0, 1.0, n)


def signals(seed: int, duration_s: float) -> Iterator[tuple[str, np.ndarray]]:
    rng = np.random.default_rng(100 + seed)
    n = int(SR_HZ * duration_s)
    t = np.arange(n) / SR_HZ
    white = rng.normal(0.0, 0.1, n)
    yield "white", white
    yield "pink", _coloured(rng, n, 1.0)
    yield "brown", _coloured(rng, n, 2.0)
    yield "gust", white * (0.5 + 0.5 * np.sin(2 * np.pi * rng.uniform(0.1, 0.5) * t))
    for rate in CLICK_RATES_HZ:
        yield f"clicks{rate}", _clicks(rng, n, rate)


def run(seeds: int) -> None:
    print(f"rhythm_pulse: {seeds} seeds, machine: {machine()}", flush=True)
    total = by_level = by_ours = 0
    for seed in range(seeds):
        for duration in DURATIONS_S:
            for name, x in signals(seed, duration):
                r = analyse_rhythm(x.astype(np.float32), SR_HZ)
                total += 1
                if r.pulse is None:
                    print(f"  {name:8s} {duration:4d} s seed {seed}: too few beats for a verdict")
                    continue
                level_says = r.pulse.level >= NET_MIN_BEAT_LEVEL
                by_level += level_says
                by_ours += r.steady
                print(
                    f"  {name:8s} {duration:4d} s seed {seed}: level={r.pulse.level:.3f} "
                    f"periodicity={r.pulse.periodicity:.3f} level_test={'steady' if level_says else '-'} "
                    f"ours={'steady' if r.steady else '-'}",
                    flush=True,
                )
    print(f"invented grids of {total} pulseless signals: level test {by_level}, ours {by_ours}")


CROPS_S = (8.0, 12.0)
CROP_OFFSETS_S = (0.0, 15.0)


def _crop_pulses(track: Track) -> Iterator[tuple[float, float, float]]:
    """(crop length [s], offset after the first beat [s], periodicity) of each crop that passes the level
    test."""
    mono, sr = mono_from_file(Path(track.audio))
    first_s = track.beats_s[0] if track.beats_s else 0.0
    for duration in CROPS_S:
        for offset in CROP_OFFSETS_S:
            lo = int((first_s + offset) * sr)
            crop = mono[lo : lo + int(duration * sr)]
            if len(crop) < int(duration * sr):
                continue
            p = analyse_rhythm(crop.astype(np.float32), sr).pulse
            if p is not None and p.level >= NET_MIN_BEAT_LEVEL:
                yield duration, offset, p.periodicity


def crops(splits: list[str]) -> None:
    print(f"rhythm_pulse crops: {' '.join(splits)}, machine: {machine()}", flush=True)
    kept: dict[float, list[float]] = {d: [] for d in CROPS_S}
    for split in splits:
        for track in split_tracks(split):
            for duration, offset, value in _crop_pulses(track):
                kept[duration].append(value)
                print(f"  {duration:4.0f} s +{offset:4.1f} s periodicity={value:.3f} {track.name}")
    for duration, values in kept.items():
        lowest = np.round(np.sort(values)[:6], 3)
        print(f"{duration:.0f} s crops passing the level test: {len(values)}; lowest periodicities {lowest}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--seeds", type=int, default=4)
    p.add_argument("--crops", nargs="+", metavar="SPLIT")
    p.add_argument("--weights", type=Path, action="append", help="score these weights (several: averaged)")
    a = p.parse_args()
    if a.weights:
        use_weights(a.weights)
    if a.crops:
        crops(a.crops)
    else:
        run(a.seeds)


if __name__ == "__main__":
    main()
