"""Rhythm analysis against the scores: every backend beside plain librosa, scored with mir_eval.

`uv run python -m bench rhythm` (or `python -m bench.rhythm [--split NAME|all] [--only NAME]`, the splits
in SPLITS, or one of the game music's GAME_SPLITS, bench/rhythm_game.py, LMMS's demo projects, "lmms",
bench/rhythm_lmms.py, or MMA's accompaniment styles, "mma" (its stdlib), "mma2" (its other libraries) and
"mma3" (casio and zoom grooves that set no time signature),
bench/rhythm_mma.py; "all" leaves these out) renders
the evaluation set (bench/rhythm_set.py) on first use and prints one row per backend: beat F-measure
(70 ms), CMLt, AMLt, downbeat F, tempo within 4 % (`tempo_ok`; `tempo_x2` also takes the tempo a metrical
level off, ×2, ×3, ×½ or ×⅓), meter right, the mean signed beat offset on matched beats, and the analysis
time. Scores follow mir_eval's conventions (the first 5 s
are trimmed from beats and downbeats); tempo within 4 % compares the median local tempo over time (see
`_tempo_ok`), meter the bar length that holds the most beats (`Track.main_beats_per_bar`).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bench.common import machine
from bench.rhythm_game import GAME_SPLITS
from bench.rhythm_game import build as game_build
from bench.rhythm_lmms import SPLIT as LMMS_SPLIT
from bench.rhythm_lmms import build as lmms_build
from bench.rhythm_mma import SPLIT as MMA_SPLIT
from bench.rhythm_mma import SPLIT2 as MMA2_SPLIT
from bench.rhythm_mma import SPLIT3 as MMA3_SPLIT
from bench.rhythm_mma import build as mma_build
from bench.rhythm_set import Track, build


@dataclass(frozen=True)
class Estimate:
    tempo_bpm: float
    beats_s: np.ndarray
    downbeats_s: np.ndarray
    beats_per_bar: int
    elapsed_s: float


Backend = Callable[[np.ndarray, int], tuple[float, np.ndarray, np.ndarray, int]]

SPLITS = ("dev", "test", "fresh", "holdout", "judge", "verdict", "proof")


def plain_librosa(mono: np.ndarray, sr: int) -> tuple[float, np.ndarray, np.ndarray, int]:
    """librosa as its docs show it: beat_track on the signal; no downbeats (every 4th beat from the first)."""
    import librosa

    tempo, frames = librosa.beat.beat_track(y=mono, sr=sr, units="frames")
    beats = librosa.frames_to_time(frames, sr=sr)
    return float(np.atleast_1d(tempo)[0]), beats, beats[::4], 4


def seed_rhythm(mono: np.ndarray, sr: int) -> tuple[float, np.ndarray, np.ndarray, int]:
    """The whole analysis as it was before this tracker (its rhythm step kept here as the reference):
    librosa's lean global tempo and beat_track on the shared onset envelope, the bar phase from accents,
    4/4 assumed. Its time is the "current analysis time" the issue's 2x budget is measured against."""
    import librosa
    from wow_audio.analysis import pipeline

    seed = pipeline.analyze(mono, sr, backend="none")
    env = seed.onset_envelope
    tempo = global_tempo(env, sr, pipeline.HOP)
    _, frames = librosa.beat.beat_track(onset_envelope=env, sr=sr, hop_length=pipeline.HOP, bpm=tempo)
    beats = librosa.frames_to_time(frames, sr=sr, hop_length=pipeline.HOP)
    phase = seed_downbeat_phase(frames, env, seed.bands["bass"], seed.bands["sub_bass"])
    positions = (np.arange(len(frames)) - phase) % 4 + 1
    return tempo, beats, beats[positions == 1], 4


def seed_downbeat_phase(frames: np.ndarray, env: np.ndarray, bass: np.ndarray, sub: np.ndarray) -> int:
    if len(frames) < 4:
        return 0
    onset = env / max(float(env.max(initial=0.0)), 1e-12)
    accent = onset[frames] + bass[frames] + sub[frames]
    return int(np.argmax([float(np.mean(accent[p::4])) for p in range(4)]))


def global_tempo(env: np.ndarray, sr: int, hop: int) -> float:
    import librosa
    from wow_audio.analysis.tempo import mean_tempogram

    tg = mean_tempogram(env, sr, hop)
    return float(librosa.feature.tempo(onset_envelope=env, sr=sr, hop_length=hop, tg=tg, aggregate=None)[0])


def full_pipeline(mono: np.ndarray, sr: int) -> tuple[float, np.ndarray, np.ndarray, int]:
    """The whole analysis the audio service runs (every feature, the default rhythm backend): its time is
    what "no more than 2x the analysis time" is measured on."""
    from wow_audio.analysis.pipeline import analyze

    f = analyze(mono, sr)
    bpb = int(np.bincount(f.beats_per_bar).argmax()) if len(f.beats_per_bar) else 0
    return f.tempo_bpm, f.beats_s, f.downbeats_s, bpb


def wow_default(mono: np.ndarray, sr: int) -> tuple[float, np.ndarray, np.ndarray, int]:
    from wow_audio.rhythm import analyse_rhythm

    r = analyse_rhythm(mono, sr)
    return r.tempo_bpm, r.beats_s, r.downbeats_s, r.main_beats_per_bar


def madmom_extra(mono: np.ndarray, sr: int) -> tuple[float, np.ndarray, np.ndarray, int]:
    """madmom's RNN + DBN downbeat tracker (the `madmom` extra; weights CC BY-NC-SA 4.0, non-commercial)."""
    from wow_audio.rhythm.backends import get_backend

    r = get_backend("madmom").run(mono.astype(np.float32), sr)
    return r.tempo_bpm, r.beats_s, r.downbeats_s, r.main_beats_per_bar


def madmom_installed() -> bool:
    from wow_audio.rhythm.backends import BackendUnavailableError, _import_madmom

    try:
        _import_madmom()
    except BackendUnavailableError:
        return False
    return True


BACKENDS: dict[str, Backend] = {
    "librosa": plain_librosa,
    "seed": seed_rhythm,
    "wow": wow_default,
    "pipeline": full_pipeline,
    "madmom": madmom_extra,
}


def score(track: Track, est: Estimate) -> dict[str, float]:
    import warnings

    import mir_eval

    warnings.filterwarnings("ignore", message="Estimated beats are empty")

    ref = mir_eval.beat.trim_beats(np.asarray(track.beats_s))
    beats = mir_eval.beat.trim_beats(np.asarray(est.beats_s))
    ref_down = mir_eval.beat.trim_beats(np.asarray(track.downbeats_s))
    downs = mir_eval.beat.trim_beats(np.asarray(est.downbeats_s))
    f = mir_eval.beat.f_measure(ref, beats)
    _cmlc, cmlt, _amlc, amlt = mir_eval.beat.continuity(ref, beats)
    fd = mir_eval.beat.f_measure(ref_down, downs) if len(ref_down) else float("nan")
    offsets = [
        b - ref[np.argmin(np.abs(ref - b))] for b in beats if len(ref) and np.min(np.abs(ref - b)) < 0.07
    ]
    return {
        "beat_f": f,
        "cmlt": cmlt,
        "amlt": amlt,
        "down_f": fd,
        "tempo_ok": _tempo_ok(np.asarray(track.beats_s), np.asarray(est.beats_s)),
        "tempo_x2": _tempo_ok(np.asarray(track.beats_s), np.asarray(est.beats_s), METRICAL_LEVELS),
        "meter_ok": float(est.beats_per_bar == track.main_beats_per_bar),
        "offset_ms": 1000 * float(np.mean(offsets)) if offsets else float("nan"),
        "abs_off_ms": 1000 * abs(float(np.mean(offsets))) if offsets else float("nan"),
        "elapsed_s": est.elapsed_s,
        "est_bpm": est.tempo_bpm,
        "est_meter": float(est.beats_per_bar),
    }


def _time_tempo(beats: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The local tempo (60 / the inter-beat interval that spans each time) at times `at` [1/min]."""
    ibi = np.diff(beats)
    k = np.clip(np.searchsorted(beats, at, side="right") - 1, 0, len(ibi) - 1)
    return 60.0 / ibi[k]


def _tempo_ok(ref: np.ndarray, est: np.ndarray, levels: tuple[float, ...] = (1.0,)) -> float:
    """Tempo within 4 %: the median over time (every 0.1 s from 5 s on, mir_eval's trim) of the local
    tempo, estimate against truth. Over time rather than over beats, so a track that changes tempo is
    weighed by how long it plays at each tempo, not by how many beats fall in each part. With more
    levels, within 4 % of the truth at any of them (MIREX's "accuracy 2": the beat a metrical level off)."""
    if len(ref) < 3 or len(est) < 3:
        return 0.0
    at = np.arange(5.0, float(ref[-1]), 0.1)
    if len(at) == 0:
        return 0.0
    truth = float(np.median(_time_tempo(ref, at)))
    ours = float(np.median(_time_tempo(est, at)))
    return float(any(abs(ours / (truth * k) - 1.0) <= 0.04 for k in levels))


METRICAL_LEVELS = (1.0, 2.0, 0.5, 3.0, 1.0 / 3.0)


def run_backend(fn: Backend, track: Track) -> Estimate:
    import soundfile as sf

    mono, sr = sf.read(track.audio, dtype="float32", always_2d=True)
    mono = mono.mean(axis=1)
    t0 = time.perf_counter()
    tempo, beats, downs, bpb = fn(mono, int(sr))
    return Estimate(tempo, np.asarray(beats), np.asarray(downs), bpb, time.perf_counter() - t0)


def table(rows: dict[str, list[dict[str, float]]]) -> None:
    keys = [
        "beat_f",
        "cmlt",
        "amlt",
        "down_f",
        "tempo_ok",
        "tempo_x2",
        "meter_ok",
        "offset_ms",
        "abs_off_ms",
        "elapsed_s",
    ]
    print(f"{'backend':10s} " + " ".join(f"{k:>9s}" for k in keys) + "   tracks")
    for name, scores in rows.items():
        means = [
            statistics.fmean([s[k] for s in scores if not np.isnan(s[k])] or [float("nan")]) for k in keys
        ]
        print(f"{name:10s} " + " ".join(f"{m:9.3f}" for m in means) + f"   {len(scores)}", flush=True)


def use_weights(paths: list[Path]) -> None:
    """Score other weights than the shipped ones (a training experiment): the default backend then runs on
    the mean of these networks' activations (one path: that network alone)."""
    from wow_audio.rhythm import model

    sets = [model.load_weights(path) for path in paths]
    one = model.activations

    def averaged(log_bands: np.ndarray, weights: object = None) -> tuple[np.ndarray, np.ndarray]:
        del weights  # the experiment's networks, whatever the caller names
        outs = [one(log_bands, w) for w in sets]
        beat, down = (np.mean([o[i] for o in outs], axis=0).astype(np.float32) for i in (0, 1))
        return beat, down

    model.activations = averaged
    print(f"weights: {', '.join(str(p) for p in paths)}", flush=True)


def split_tracks(split: str) -> list[Track]:
    """The tracks of one split (an older one, a game split, lmms or an mma split), built on first use."""
    if split in GAME_SPLITS:
        return game_build(split)
    if split == LMMS_SPLIT:
        return lmms_build()
    if split in (MMA_SPLIT, MMA2_SPLIT, MMA3_SPLIT):
        return mma_build(split)
    return [t for t in build() if split in ("all", t.split)]


def run(split: str = "all", only: list[str] | None = None, verbose: bool = False) -> None:
    """Every backend on the evaluation set; with split "all", one table each for dev, test and all tracks
    from the same runs."""
    tracks = split_tracks(split)
    print(f"rhythm: {len(tracks)} tracks ({split}), machine: {machine()}", flush=True)
    rows: dict[str, list[tuple[str, dict[str, float]]]] = {}
    for name, fn in BACKENDS.items():
        if only and name not in only:
            continue
        if name == "madmom" and not madmom_installed():
            print("madmom: not installed (uv sync --all-packages --extra madmom); row left out", flush=True)
            continue
        rows[name] = []
        for t in tracks:
            s = score(t, run_backend(fn, t))
            rows[name].append((t.split, s))
            if verbose:
                print(
                    f"  {name:8s} {t.split:4s} {t.meter:5s} {t.tempo_bpm:6.1f} "
                    + " ".join(f"{k}={v:.2f}" for k, v in s.items())
                    + f"  {t.name}",
                    flush=True,
                )
    for part in (*SPLITS, "all") if split == "all" else (split,):
        print(f"-- {part} --")
        table({k: [s for sp, s in v if part in ("all", sp)] for k, v in rows.items()})


def timing(repeats: int = 5, n_tracks: int = 8) -> None:
    """Analysis time, the whole pipeline with the new tracker against it with the seed's rhythm step:
    the same tracks, one warm-up each, then `repeats` rounds run interleaved; the median round and its
    min-max, and their ratio (the issue's budget: at most 2x)."""
    import soundfile as sf

    tracks = build()[:n_tracks]
    audio = []
    for t in tracks:
        y, sr = sf.read(t.audio, dtype="float32", always_2d=True)
        audio.append((y.mean(axis=1), int(sr)))
    sides = {"seed": seed_rhythm, "pipeline": full_pipeline}
    for fn in sides.values():
        for y, sr in audio:
            fn(y, sr)
    rounds: dict[str, list[float]] = {k: [] for k in sides}
    for _ in range(repeats):
        for name, fn in sides.items():
            t0 = time.perf_counter()
            for y, sr in audio:
                fn(y, sr)
            rounds[name].append(time.perf_counter() - t0)
    total_s = sum(len(y) / sr for y, sr in audio)
    for name, r in rounds.items():
        print(
            f"time {name:9s} median {statistics.median(r):.3f} s (min {min(r):.3f}, max {max(r):.3f}) "
            f"for {total_s:.0f} s of audio in {len(audio)} tracks",
            flush=True,
        )
    ratio = statistics.median(rounds["pipeline"]) / statistics.median(rounds["seed"])
    print(f"time ratio pipeline / seed: {ratio:.2f}x (budget 2x)", flush=True)


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    p.add_argument(
        "--split",
        default="all",
        choices=[*SPLITS, *GAME_SPLITS, LMMS_SPLIT, MMA_SPLIT, MMA2_SPLIT, MMA3_SPLIT, "all"],
    )
    p.add_argument("--only", action="append")
    p.add_argument("-v", "--verbose", action="store_true")
    p.add_argument("--timing", action="store_true", help="only the warmed, repeated time comparison")
    p.add_argument("--repeats", type=int, default=5, help="rounds of the time comparison")
    p.add_argument("--weights", type=Path, action="append", help="score these weights (several: averaged)")
    p.add_argument("--no-timing", action="store_true", help="the table only")
    a = p.parse_args()
    if a.weights:
        use_weights(a.weights)
    if a.timing:
        timing(a.repeats)
    else:
        run(a.split, a.only, a.verbose)
        if not a.no_timing:
            timing(a.repeats)
