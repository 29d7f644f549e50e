"""Section boundaries: ours (Foote novelty with a threshold, `wow_audio.analysis.structure.sections`)
against the reference (librosa's agglomerative segmentation into one section per ~20 s, as the seed did).

`python -m bench.sections [--split S ...] [--medleys N] [--seed K]`

No score in the rhythm set marks its sections, so the truth is made where it is known:
- **medleys**: 2–4 excerpts of 15–35 s from different tracks of the named splits, each at the same
  loudness, cut end to end; a section starts at 0 and at each cut;
- **loops**: one bar of a track (between its second and third true downbeats) repeated for 60 s; it has
  one section, and every boundary found in it is invented.

Both sides get the same input: the beats of our rhythm analysis and librosa's chroma and MFCC of one STFT
(bench/audio_reference.py), so only the segmentation differs. Printed per side: hit-rate F at ±3 s and
±0.5 s on the medleys (mir_eval.segment.detection), sections found beyond the truth per item, sections
shorter than 4 s, loops given any boundary, and the section step's time per item.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import librosa
import mir_eval
import numpy as np
import numpy.typing as npt
from wow_audio.analysis.pipeline import HOP, Features, analyze, mono_from_file
from wow_audio.analysis.structure import sections

from bench.audio_reference import reference_sections
from bench.common import interleaved, machine
from bench.rhythm import split_tracks
from bench.rhythm_set import Track

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
SR_HZ = 22_050
EXCERPT_S = (15.0, 35.0)
LOOP_S = 60.0
TINY_S = 4.0
"""A section shorter than this is no section an artist would place a clip on [s]."""
DEFAULT_SPLITS = ("holdout", "judge", "verdict")
"""Splits the section work never read: it was tuned on dev medleys and checked on test medleys."""


@dataclass(frozen=True)
class Item:
    kind: str
    """'medley' or 'loop'."""
    audio: F32
    starts_s: list[float]
    """True section starts [s; item time], from 0."""

    @property
    def duration_s(self) -> float:
        return len(self.audio) / SR_HZ


@dataclass(frozen=True)
class Inputs:
    """What both segmentations are given for one item."""

    chroma: F32
    mfcc: F32
    feats: Features


def _mono(track: Track) -> F32:
    y, sr = mono_from_file(Path(track.audio))
    return np.asarray(librosa.resample(y, orig_sr=sr, target_sr=SR_HZ), dtype=np.float32)


def _level(y: F32) -> F32:
    return np.asarray(y / max(1e-6, float(np.sqrt(np.mean(y**2)))) * 0.1, dtype=np.float32)


def medley(excerpts: list[F32]) -> Item:
    """Excerpts cut end to end, each a section."""
    starts = np.cumsum([0, *[len(e) for e in excerpts[:-1]]]) / SR_HZ
    return Item("medley", np.concatenate(excerpts), [float(s) for s in starts])


def medleys(tracks: list[Track], count: int, rng: np.random.Generator) -> list[Item]:
    audio = {t.name: _mono(t) for t in tracks}
    names = sorted(audio)
    out = []
    for _ in range(count):
        picked = rng.choice(len(names), int(rng.integers(2, 5)), replace=False)
        excerpts = []
        for k in picked:
            y = audio[names[k]]
            n = min(len(y), int(rng.uniform(*EXCERPT_S) * SR_HZ))
            at = int(rng.integers(0, max(1, len(y) - n)))
            excerpts.append(_level(y[at : at + n]))
        out.append(medley(excerpts))
    return out


def loop(track: Track, y: F32) -> Item | None:
    """One bar of the track, repeated for LOOP_S; None if the track has fewer than three downbeats."""
    if len(track.downbeats_s) < 3:
        return None
    bar = y[int(track.downbeats_s[1] * SR_HZ) : int(track.downbeats_s[2] * SR_HZ)]
    reps = int(np.ceil(LOOP_S * SR_HZ / max(1, len(bar))))
    return Item("loop", _level(np.tile(bar, reps)[: int(LOOP_S * SR_HZ)]), [0.0])


def inputs(item: Item) -> Inputs:
    feats = analyze(item.audio, SR_HZ)
    power = np.abs(librosa.stft(item.audio, n_fft=2048, hop_length=HOP)) ** 2
    chroma = librosa.feature.chroma_stft(S=power, sr=SR_HZ, tuning=0.0)
    mel_db = librosa.power_to_db(librosa.feature.melspectrogram(S=power, sr=SR_HZ))
    mfcc = librosa.feature.mfcc(S=mel_db, n_mfcc=13)
    return Inputs(chroma.astype(np.float32), mfcc.astype(np.float32), feats)


def ours(x: Inputs) -> F64:
    return sections(x.chroma, x.mfcc, x.feats)


def reference(x: Inputs) -> F64:
    frames = librosa.time_to_frames(x.feats.beats_s, sr=SR_HZ, hop_length=HOP)
    return np.asarray(reference_sections(x.chroma, x.mfcc, frames, x.feats.duration_s, SR_HZ))


def _intervals(starts: list[float] | F64, duration_s: float) -> F64:
    s = np.asarray(starts, dtype=np.float64)
    return np.stack([s, np.append(s[1:], duration_s)], axis=1)


@dataclass(frozen=True)
class Score:
    f3: float
    f05: float
    extra_per_item: float
    tiny: int
    loops_split: int
    loops: int


def score(items: list[Item], found: list[F64]) -> Score:
    f3, f05, extra, tiny, split = [], [], [], 0, 0
    for item, est in zip(items, found, strict=True):
        ref, hyp = _intervals(item.starts_s, item.duration_s), _intervals(est, item.duration_s)
        if item.kind == "medley":
            f3.append(mir_eval.segment.detection(ref, hyp, window=3.0, trim=True)[2])
            f05.append(mir_eval.segment.detection(ref, hyp, window=0.5, trim=True)[2])
        elif len(est) > 1:
            split += 1
        extra.append(len(est) - len(item.starts_s))
        tiny += int(np.sum(np.diff(hyp, axis=1) < TINY_S))
    loops = sum(i.kind == "loop" for i in items)
    return Score(
        float(np.mean(f3)) if f3 else float("nan"),
        float(np.mean(f05)) if f05 else float("nan"),
        float(np.mean(extra)),
        tiny,
        split,
        loops,
    )


def build(splits: list[str], count: int, seed: int) -> list[Item]:
    tracks = [t for s in splits for t in split_tracks(s)]
    items = medleys(tracks, count, np.random.default_rng(seed))
    for t in tracks:
        made = loop(t, _mono(t))
        if made is not None:
            items.append(made)
    return items


def run(splits: list[str], count: int, seed: int) -> None:
    items = build(splits, count, seed)
    print(f"sections: {count} medleys and {len(items) - count} loops ({', '.join(splits)}), seed {seed}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M %Z')}, machine: {machine()}")
    prepared = [inputs(i) for i in items]
    sides: dict[str, Callable[[Inputs], F64]] = {"reference": reference, "ours": ours}
    times = interleaved({name: _over(fn, prepared) for name, fn in sides.items()})
    print("side        F(3 s)  F(0.5 s)  extra/item  <4 s  loops split  step per item")
    for name, fn in sides.items():
        s = score(items, [fn(x) for x in prepared])
        per = times[name].per(len(items))
        print(
            f"{name:10s}  {s.f3:6.3f}  {s.f05:8.3f}  {s.extra_per_item:+10.2f}  {s.tiny:4d}"
            f"  {s.loops_split:5d}/{s.loops:<5d}  {per.median_s * 1e3:.2f} ms"
        )
    ratio = times["reference"].median_s / times["ours"].median_s
    print(f"time ratio (reference / ours): {ratio:.2f}x")


def _over(fn: Callable[[Inputs], F64], prepared: list[Inputs]) -> Callable[[], list[F64]]:
    return lambda: [fn(x) for x in prepared]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--split", nargs="+", default=list(DEFAULT_SPLITS))
    p.add_argument("--medleys", type=int, default=40)
    p.add_argument("--seed", type=int, default=7)
    a = p.parse_args()
    run(a.split, a.medleys, a.seed)


if __name__ == "__main__":
    main()
