"""How the default tracker's beats divide (wow_audio.rhythm.tatum), against the scores' time signatures.

`uv run python -m bench.rhythm_tatum [--log PATH]` tracks every track of the evaluation set, reads how far
its mean beat profile's thirds stand above its halves and quarters, and prints, per split, how often the
division in two or three is right at each margin, over the tracks whose tempo is right (on the others the
tracked beat is not the score's, and neither is its division). A score's beat divides in three when its
time signature is compound (6/8, 9/8, 12/8: a numerator that is a multiple of 3 above 3 over 8 or finer).
The margin is chosen on dev and test; the other splits are read, not tuned on. `always2` is the reference:
every beat in two, as every analysis said before.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from bench.common import machine
from bench.rhythm import SPLITS, _tempo_ok
from bench.rhythm_set import Track, build

MARGINS = (1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.7, 2.0)
TUNED_ON = ("dev", "test")


def compound(meter: str) -> bool:
    num, _, den = meter.partition("/")
    try:
        n, d = int(num), int(den)
    except ValueError:
        return False
    return n % 3 == 0 and n > 3 and d >= 8


def measure(track: Track) -> dict[str, object]:
    import soundfile as sf
    from wow_audio.rhythm import analyse_features
    from wow_audio.rhythm.features import rhythm_features
    from wow_audio.rhythm.tatum import beat_profiles, thirds_ratio

    y, sr = sf.read(track.audio, dtype="float32", always_2d=True)
    feats = rhythm_features(y.mean(axis=1), int(sr))
    r = analyse_features(feats)
    row: dict[str, object] = {"name": track.name, "split": track.split, "meter": track.meter}
    row["truth3"] = compound(track.meter)
    row["level_ok"] = bool(_tempo_ok(np.asarray(track.beats_s), r.beats_s)) if len(r.beats_s) else False
    row["ratio"] = thirds_ratio(beat_profiles(feats.activation, r.beats_s))
    # What the analysis says, beat by beat through its sections.
    per_beat = [next((s.subdivision for s in r.sections if s.start_s <= b < s.end_s), 2) for b in r.beats_s]
    want = 3 if row["truth3"] else 2
    row["shipped"] = float(np.mean([p == want for p in per_beat])) if per_beat else 0.0
    return row


def report(rows: list[dict[str, object]]) -> None:
    head = " ".join(f"m={m:<5.2f}" for m in MARGINS)
    print(f"{'split':8s} {'tracks':>6s} {'compound':>8s} {'always2':>7s} {head} shipped(beats)")
    for part in (*SPLITS, "tuned", "unseen", "all"):
        chosen = [
            r
            for r in rows
            if r["level_ok"]
            and (
                part == "all"
                or r["split"] == part
                or (part == "tuned" and r["split"] in TUNED_ON)
                or (part == "unseen" and r["split"] not in TUNED_ON)
            )
        ]
        if not chosen:
            continue
        cells = []
        for m in MARGINS:
            right = sum((float(r["ratio"]) > m) == r["truth3"] for r in chosen)  # type: ignore[arg-type]
            cells.append(f"{right / len(chosen):7.3f}")
        n3 = sum(bool(r["truth3"]) for r in chosen)
        shipped = float(np.mean([float(r["shipped"]) for r in chosen]))  # type: ignore[arg-type]
        always2 = 1.0 - n3 / len(chosen)  # the reference: every beat in two, as before
        print(f"{part:8s} {len(chosen):6d} {n3:8d} {always2:7.3f} " + " ".join(cells) + f" {shipped:7.3f}")


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--log", type=Path, help="write every track's row here (JSON lines)")
    args = p.parse_args()
    print(f"rhythm_tatum: machine {machine()}", flush=True)
    rows = [measure(t) for t in build()]
    if args.log:
        args.log.write_text("".join(json.dumps(r) + "\n" for r in rows))
    report(rows)


if __name__ == "__main__":
    main()
