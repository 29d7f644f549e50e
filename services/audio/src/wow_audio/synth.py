"""Synthetic music with a known structure, for tests, benchmarks and the example project: 120 BPM, a 50 Hz
bass note on every beat, a 5 kHz hat on every off-beat, louder downbeats, and optionally a pad entering
halfway (a section boundary)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

F32 = npt.NDArray[np.float32]


def click_track(
    duration_s: float = 20.0,
    sr: int = 48_000,
    bpm: float = 120.0,
    first_beat_s: float = 0.5,
    stereo: bool = True,
    second_half_pad: bool = False,
    seed: int = 0,
) -> F32:
    rng = np.random.default_rng(seed)
    n = int(duration_s * sr)
    y = np.zeros(n, np.float64)
    beat = 60.0 / bpm
    beats = np.arange(first_beat_s, duration_s - 0.3, beat)
    kick_t = np.arange(int(0.2 * sr)) / sr
    kick = np.sin(2 * np.pi * 50 * kick_t) * np.exp(-kick_t * 15)
    click = np.convolve(rng.normal(0, 1.2, int(0.004 * sr)), np.ones(24) / 24, mode="same")
    kick[: len(click)] += click  # the beater's click: a sharp onset, low-passed (nulls from 2 kHz up)
    hat_t = np.arange(int(0.03 * sr)) / sr
    hat = np.sin(2 * np.pi * 5000 * hat_t) * np.exp(-hat_t * 150)
    for i, b in enumerate(beats):
        gain = 0.9 if i % 4 == 0 else 0.55
        _add(y, int(b * sr), gain * kick)
        _add(y, int((b + beat / 2) * sr), 0.12 * hat)
    if second_half_pad:
        t = np.arange(n) / sr
        pad = 0.08 * np.sin(2 * np.pi * 440 * t) * (t > duration_s / 2)
        y += pad
    y = np.clip(y, -1, 1).astype(np.float32)
    return np.asarray(np.stack([y, y], axis=1) if stereo else y, dtype=np.float32)


def _add(y: npt.NDArray[np.float64], at: int, x: npt.NDArray[np.float64]) -> None:
    end = min(len(y), at + len(x))
    if at < end:
        y[at:end] += x[: end - at]
