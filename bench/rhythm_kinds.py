"""The rhythm bench's per-track lines (rounded to two places) summed by split and by kind of piece (band
tune or score with its own parts): `python -m bench.rhythm_kinds LOG` on the output of
`python -m bench.rhythm -v` (the game splits' tracks by whether their files state a meter).

The tables in bench/RESULTS.md that split the figures by kind are printed by this, from the run's raw log.
"""

from __future__ import annotations

import argparse
import re
import statistics
from collections import defaultdict
from pathlib import Path

LINE = re.compile(r"^\s+(?P<backend>\S+)\s+(?P<split>\S+)\s+\S+\s+\S+ (?P<scores>.*?)\s\s(?P<name>\S+)$")
METRICS = ("beat_f", "down_f", "tempo_ok", "meter_ok")


def kinds(with_game: bool = False) -> dict[str, str]:
    """Per track name, "score" (its own parts) or "band" (a tune with the band arrangement); with_game,
    also the game music's, "game" where the file states its meter and "game4" where its bars are the MIDI
    standard's default 4/4 (bench/rhythm_game.py)."""
    from bench.rhythm_set import every_piece

    out = {p.name: "score" if p.arrange == "score" else "band" for p in every_piece()}
    if with_game:
        from bench.rhythm_game import build

        out |= {t.name: "game" if t.meter_stated else "game4" for t in build()}
    return out


def parse(text: str) -> list[tuple[str, str, str, dict[str, float]]]:
    """(backend, split, track name, scores) per per-track line of the log."""
    out = []
    for line in text.splitlines():
        m = LINE.match(line)
        if m:
            scores = dict(kv.split("=") for kv in m["scores"].split())
            out.append((m["backend"], m["split"], m["name"], {k: float(v) for k, v in scores.items()}))
    return out


def summarise(rows: list[tuple[str, str, str, dict[str, float]]], kind_of: dict[str, str]) -> None:
    groups: dict[tuple[str, str, str], list[dict[str, float]]] = defaultdict(list)
    for backend, split, name, scores in rows:
        kind = kind_of[name]
        groups[(backend, split, kind)].append(scores)
        if split in ("dev", "test", "fresh"):  # the splits tuned on; the later ones each judged
            groups[(backend, "dev+test+fresh", kind)].append(scores)
    print(f"{'backend':9s} {'split':15s} {'kind':6s} tracks " + " ".join(f"{m:>9s}" for m in METRICS))
    for (backend, split, kind), group in sorted(groups.items()):
        means = [statistics.fmean(s[m] for s in group) for m in METRICS]
        print(f"{backend:9s} {split:15s} {kind:6s} {len(group):6d} " + " ".join(f"{x:9.3f}" for x in means))


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    p.add_argument("log", type=Path)
    args = p.parse_args()
    rows = parse(args.log.read_text())
    summarise(rows, kinds(with_game=any(name.startswith("freedoom-") for _b, _s, name, _ in rows)))
