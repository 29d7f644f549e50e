"""Fit the metrical-level model (wow_audio/rhythm/level.py, `level.json`) on the evaluation set's tuning splits.

`uv run python -m bench.rhythm_level_fit [--write]`: for each track of FIT_SPLITS, the tracker's grid before
its level is settled, the model's features on it, and the label the truth gives it: `keep` (the grid's
tempo within 4 % of the truth's), `halve` (twice the truth's) or `double` (half of it); tracks at any other
level (×3, no pulse) are left out of the fit. It prints each split's result when the model is fitted on the
others (tracks mended and broken, leave one split out), for each L2 strength in L2_GRID; then fits on every
fit split with the strength that broke the fewest tracks per track mended, and with --write stores it.

The split the model is judged on (`game2`, bench/runs/rhythm-game-protocol-2026-12-24.txt) and `proof` are
never read here.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.optimize

from bench.common import machine
from bench.rhythm import _tempo_ok
from bench.rhythm_game import GAME_SPLITS
from bench.rhythm_game import build as game_build
from bench.rhythm_set import CACHE, Track, build

FIT_SPLITS = ("dev", "test", "fresh", "holdout", "judge", "verdict", "game")
NEVER = ("game2", "proof")
L2_GRID = (0.3, 1.0, 3.0, 10.0)
FEATURE_CACHE = CACHE.parent / "level-features-v1.json"


@dataclass(frozen=True)
class Row:
    name: str
    split: str
    features: list[float]
    label: int
    """Index into LEVELS, or -1 (another level: left out of the fit)."""


def _label(track: Track, beats_s: np.ndarray) -> int:
    ref = np.asarray(track.beats_s)
    for index, k in enumerate((1.0, 2.0, 0.5)):
        if _tempo_ok(ref, beats_s, (k,)):
            return index
    return -1


def _row(track: Track) -> Row | None:
    import soundfile as sf
    from wow_audio.rhythm import tracked_grid, undouble
    from wow_audio.rhythm.features import FPS, rhythm_features
    from wow_audio.rhythm.level import level_features

    y, sr = sf.read(track.audio, dtype="float32", always_2d=True)
    feats = rhythm_features(y.mean(axis=1), int(sr))
    tracked = tracked_grid(feats)
    if tracked is None or tracked[1].down_act is None:
        return None
    feats, grid = tracked
    times, _ = undouble(feats.activation, grid.times_s)
    if len(times) < 16:
        return None
    x = level_features(
        feats.activation, grid.down_act.astype(np.float64), grid.onsets, feats.bass, times, FPS
    )
    return Row(track.name, track.split, [float(v) for v in x], _label(track, times))


def rows(splits: tuple[str, ...] = FIT_SPLITS) -> list[Row]:
    assert not set(splits) & set(NEVER)
    cached = json.loads(FEATURE_CACHE.read_text()) if FEATURE_CACHE.exists() else {}
    tracks = [t for t in build() if t.split in splits]
    for split in GAME_SPLITS:
        if split in splits:
            tracks += game_build(split)
    out = []
    for t in tracks:
        key = f"{t.split}/{t.name}/{Path(t.audio).name}"
        if key not in cached:
            row = _row(t)
            cached[key] = None if row is None else row.__dict__
            FEATURE_CACHE.write_text(json.dumps(cached))
        if cached[key] is not None:
            out.append(Row(**cached[key]))
    return out


def fit(x: np.ndarray, y: np.ndarray, l2: float, n_levels: int = 3) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Multinomial logistic regression on standardised features, L2 on the weights (not the biases)."""
    mean, scale = x.mean(axis=0), x.std(axis=0) + 1e-9
    z = np.hstack([np.ones((len(x), 1)), (x - mean) / scale])
    onehot = np.eye(n_levels)[y]

    def loss(flat: np.ndarray) -> tuple[float, np.ndarray]:
        w = flat.reshape(n_levels, z.shape[1])
        logits = z @ w.T
        logits -= logits.max(axis=1, keepdims=True)
        p = np.exp(logits)
        p /= p.sum(axis=1, keepdims=True)
        nll = -float(np.sum(onehot * np.log(p + 1e-12))) / len(z)
        grad = (p - onehot).T @ z / len(z)
        reg = w.copy()
        reg[:, 0] = 0.0
        return nll + 0.5 * l2 * float(np.sum(reg * reg)) / len(z), (grad + l2 * reg / len(z)).ravel()

    res = scipy.optimize.minimize(loss, np.zeros(n_levels * z.shape[1]), jac=True, method="L-BFGS-B")
    return mean, scale, res.x.reshape(n_levels, z.shape[1])


def predict(model: tuple[np.ndarray, np.ndarray, np.ndarray], x: np.ndarray) -> np.ndarray:
    mean, scale, w = model
    z = np.hstack([np.ones((len(x), 1)), (x - mean) / scale])
    return np.argmax(z @ w.T, axis=1)


def cross_validate(data: list[Row], l2: float) -> tuple[int, int]:
    """Tracks mended and broken over all splits, each predicted by the model fitted on the others."""
    mended = broken = 0
    for split in FIT_SPLITS:
        train = [r for r in data if r.split != split and r.label >= 0]
        test = [r for r in data if r.split == split and r.label >= 0]
        if not test:
            continue
        model = fit(np.array([r.features for r in train]), np.array([r.label for r in train]), l2)
        pred = predict(model, np.array([r.features for r in test]))
        m = sum(1 for r, p in zip(test, pred, strict=True) if r.label != 0 and p == r.label)
        b = sum(1 for r, p in zip(test, pred, strict=True) if r.label == 0 and p != 0)
        w = sum(1 for r, p in zip(test, pred, strict=True) if r.label != 0 and p not in (0, r.label))
        print(f"  l2={l2:<5} {split:8s} tracks {len(test):3d}  mended {m:2d}  broken {b:2d}  wrong way {w:2d}")
        mended, broken = mended + m, broken + b + w
    return mended, broken


def main() -> None:
    from wow_audio.rhythm.level import FEATURES, LEVEL_PATH, LEVELS

    ap = argparse.ArgumentParser()
    ap.add_argument("--write", action="store_true", help=f"store the fitted model in {LEVEL_PATH.name}")
    a = ap.parse_args()
    print(f"level model: machine {machine()}", flush=True)
    data = rows()
    counts = {lvl: sum(1 for r in data if r.label == i) for i, lvl in enumerate(LEVELS)}
    print(f"tracks {len(data)}, labels {counts}, other levels {sum(1 for r in data if r.label < 0)}")
    results = {}
    for l2 in L2_GRID:
        mended, broken = cross_validate(data, l2)
        results[l2] = (mended, broken)
        print(f"l2={l2}: mended {mended}, broken {broken} (leave one split out)", flush=True)
    best = max(L2_GRID, key=lambda l2: (results[l2][0] - results[l2][1], -l2))
    labelled = [r for r in data if r.label >= 0]
    mean, scale, w = fit(np.array([r.features for r in labelled]), np.array([r.label for r in labelled]), best)
    print(f"chosen l2={best}")
    for lvl, row in zip(LEVELS, w, strict=True):
        print(f"  {lvl:7s} bias {row[0]:+.2f} " + " ".join(f"{f}={v:+.2f}" for f, v in zip(FEATURES, row[1:], strict=True)))
    if a.write:
        doc = {
            "features": list(FEATURES),
            "levels": list(LEVELS),
            "mean": mean.tolist(),
            "scale": scale.tolist(),
            "weights": w.tolist(),
            "l2": best,
            "fitted_on": list(FIT_SPLITS),
            "tracks": len(labelled),
            "by": "bench/rhythm_level_fit.py",
        }
        LEVEL_PATH.write_text(json.dumps(doc, indent=1) + "\n")
        print(f"wrote {LEVEL_PATH}")


if __name__ == "__main__":
    main()
