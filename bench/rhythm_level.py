"""Can the tracked beat's metrical level be told from the network's activations? A study, not a benchmark.

`python -m bench.rhythm_level [--splits dev,test,...]` runs the default backend's beat chain on the
evaluation set's tracks (never the proof split: it is kept for judging a rule this study might find), and
`--classical N` on N of the training's classical excerpts (`bench/rhythm_train.py`), and
prints, per track, three cues at the tracked level, and then what one family of rules would have done:

- `mid`: the beat activation half-way between the tracked beats against on them (medians). Near 0 when
  nothing sounds between the beats, which is what a tracker locked to the running eighths sees.
- `down`: the larger of the downbeat activation's contrast on every other and on every third tracked beat
  (log of the strongest phase's mean over the rest's). High where the network knows the bar (the band
  tunes); low where it does not (most scores with their own parts).
- `c2`, `c3`: the same contrast of the beat activation.

The rule "above `min_bpm`, with `mid` below `max_mid` and `down` below `max_down`, keep every other (every
third, where `c3` > `c2`) beat" is scored by how many tracks it would bring to the right tempo (within 4 %)
and how many right ones it would break. On the training's classical excerpts it fixes several times what
it breaks; on the evaluation set it breaks as many as it fixes. One setting (150 BPM, 0.05, 1.0) was
built into the tracker and judged on the proof split: no better there, so it was taken out again
(docs/rhythm.md, "The beat's level").
"""

from __future__ import annotations

import argparse
import datetime
import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bench.common import machine
from bench.rhythm_set import Track, build

TOLERANCE = 0.04


@dataclass(frozen=True)
class Cues:
    bpm: float
    mid: float
    down: float
    c2: float
    c3: float


def _peaks(act: np.ndarray, times_s: np.ndarray) -> np.ndarray:
    from wow_audio.rhythm import _peaks as peaks

    return peaks(act, times_s)


def _contrast(values: np.ndarray, group: int) -> float:
    """log(mean of the strongest of `group` interleaved phases / mean of the others)."""
    means = np.array([float(np.mean(values[p::group])) for p in range(group)])
    best = int(np.argmax(means))
    rest = float(np.mean(np.delete(means, best)))
    return float(np.log(max(means[best], 1e-9) / max(rest, 1e-9)))


def track_cues(track: Track) -> Cues | None:
    """The cues of one evaluation track."""
    import soundfile as sf
    from wow_audio.rhythm.features import rhythm_features

    y, sr = sf.read(track.audio, dtype="float32", always_2d=True)
    feats = rhythm_features(y.mean(axis=1), int(sr))
    return cues(feats.log_bands, feats.activation)  # type: ignore[arg-type]


def excerpt_cues(path: Path) -> tuple[Cues | None, float]:
    """The cues of one training excerpt (its stored spectrogram) and its true tempo [1/min]."""
    from wow_audio.rhythm.features import FPS, _flux, _scale

    z = np.load(path)
    spec = z["spec"].astype(np.float32)
    beats_s = np.flatnonzero(z["target"][0]) / FPS
    true_bpm = 60.0 / float(np.median(np.diff(beats_s))) if len(beats_s) > 2 else 0.0
    return cues(spec, _scale(_flux(spec))), true_bpm


def cues(log_bands: np.ndarray, onsets: np.ndarray) -> Cues | None:
    """The cues at the level the default backend tracks (its beats before the bar step)."""
    from wow_audio.rhythm import model, undouble, within_sound
    from wow_audio.rhythm.beats import NETWORK_PRIOR_OCTAVES, track_beats
    from wow_audio.rhythm.features import FPS, RhythmFeatures

    beat_act, down_act = model.activations(log_bands)
    n = log_bands.shape[1]
    empty = np.zeros((12, n), np.float32)
    net = RhythmFeatures(beat_act.astype(np.float64), onsets, empty, empty, np.zeros(n), n / FPS, log_bands)
    times = track_beats(net, 0.0, NETWORK_PRIOR_OCTAVES).beats_s
    if len(times) < 12:
        return None
    times, _ = undouble(net.activation, within_sound(times, onsets))
    if len(times) < 12:
        return None
    on, between = _peaks(net.activation, times), _peaks(net.activation, (times[1:] + times[:-1]) / 2)
    downs = _peaks(down_act.astype(np.float64), times)
    return Cues(
        bpm=60.0 / float(np.median(np.diff(times))),
        mid=float(np.median(between) / (np.median(on) + 1e-9)),
        down=max(_contrast(downs, 2), _contrast(downs, 3)),
        c2=_contrast(on, 2),
        c3=_contrast(on, 3),
    )


def right(bpm: float, true_bpm: float) -> bool:
    return abs(bpm / true_bpm - 1.0) <= TOLERANCE


def outcome(c: Cues, true_bpm: float, min_bpm: float, max_mid: float, max_down: float) -> int:
    """+1 when the rule brings the track to the right tempo, −1 when it breaks a right one, else 0."""
    if c.bpm < min_bpm or c.mid > max_mid or c.down > max_down:
        return 0
    group = 3 if c.c3 > c.c2 else 2
    return int(right(c.bpm / group, true_bpm)) - int(right(c.bpm, true_bpm))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--splits", default="dev,test,fresh,holdout,judge,verdict")
    ap.add_argument("--classical", type=int, default=0, help="study this many classical training excerpts")
    a = ap.parse_args()
    splits = set(a.splits.split(","))
    if "proof" in splits:
        raise SystemExit("the proof split judges a rule; it is not studied")
    print(f"rhythm level study, {datetime.date.today()}, machine: {machine()}")
    rows: list[tuple[str, float, Cues]] = []
    if a.classical:
        from bench.rhythm_train import build_classical

        for path in build_classical(a.classical):
            c, true_bpm = excerpt_cues(Path(path))
            if c is not None and true_bpm > 0:
                rows.append((Path(path).stem, true_bpm, c))
    else:
        rows = [(t.name, t.tempo_bpm, c) for t in build() if t.split in splits if (c := track_cues(t))]
    for name, true_bpm, c in rows:
        print(
            f"bpm={c.bpm:6.1f} true={true_bpm:6.1f} mid={c.mid:.2f} down={c.down:5.2f} "
            f"c2={c.c2:.2f} c3={c.c3:.2f}  {name}"
        )
    print(f"{len(rows)} tracks; the rule coarsens above min_bpm when mid < max_mid and down < max_down")
    print("min_bpm max_mid max_down  fixed broken")
    for min_bpm, max_mid, max_down in itertools.product((130, 150, 170), (0.03, 0.05, 0.1), (0.8, 1.0, 1.5)):
        results = [outcome(c, true_bpm, min_bpm, max_mid, max_down) for _, true_bpm, c in rows]
        print(f"{min_bpm:7d} {max_mid:7.2f} {max_down:8.1f} {results.count(1):6d} {results.count(-1):6d}")


if __name__ == "__main__":
    main()
