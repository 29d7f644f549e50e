"""The groove training songs: a tempo near the style's, a numbered bar for every bar, chords MMA can read."""

from __future__ import annotations

import random
import re

from hypothesis import given
from hypothesis import strategies as st

from bench.rhythm_mma import parse_style
from bench.rhythm_train import MAX_SECONDS, MMA_BPM, MMA_TEMPO_SCALE, NOT_A_MAIN_GROOVE, mma_training_song

STYLE = """Begin Doc
  A plain rock beat. Best at 110 to 130 bpm.
End
Time {beats}
TimeSig {beats} 4
DefGroove PlainRock   The basic beat.
"""


@given(st.integers(0, 10_000), st.sampled_from([3, 4, 6]), st.booleans())
def test_a_training_song_fills_the_excerpt_in_numbered_bars_of_chords(
    seed: int, beats: int, stated: bool
) -> None:
    text = (
        STYLE.format(beats=beats)
        if stated
        else STYLE.format(beats=beats).replace("Best at 110 to 130 bpm.", "")
    )
    style = parse_style("rock", text)
    assert style is not None
    lines = mma_training_song(style, "PlainRock", random.Random(seed)).splitlines()
    assert lines[2] == "Groove PlainRock" and lines[0].startswith("RndSeed ")
    bpm = float(lines[1].split()[1])
    low, high = (120 * MMA_TEMPO_SCALE[0], 120 * MMA_TEMPO_SCALE[1]) if stated else MMA_BPM
    assert low - 0.1 <= bpm <= high + 0.1
    bars = lines[3:]
    assert [int(b.split()[0]) for b in bars] == list(range(1, len(bars) + 1))
    assert len(bars) * beats * 60.0 / bpm >= MAX_SECONDS + 10.0  # the excerpt is cut inside the music
    for bar in bars:
        cells = bar.split()[1:]
        # One chord for the bar, or one per beat with "/" holding the chord before it.
        assert len(cells) in (1, beats) and re.fullmatch(r"[A-G][#b]?m?", cells[0])
        assert all(c == "/" or re.fullmatch(r"[A-G][#b]?m?", c) for c in cells)


def test_intros_endings_and_fills_are_no_main_groove() -> None:
    assert not NOT_A_MAIN_GROOVE.search("60sRockSusPlus")
    assert all(NOT_A_MAIN_GROOVE.search(g) for g in ("RockIntro", "RockEnd", "BluesFill", "JazzBreak"))
