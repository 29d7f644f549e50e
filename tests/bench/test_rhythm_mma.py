"""The mma split's rules: which styles play their notated quarter as the beat, at what tempo, for how long."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from bench.rhythm_mma import DRAWN_BPM, other_styles, parse_style, song, stated_bpm, styles
from bench.rhythm_set import MAX_SECONDS

ROCK = """// rock
Begin Doc
  A plain rock beat, good for songs in the 1950s style. Best at 110 to 130 bpm.
End
SeqClear
Time 4
TimeSig 4 4
DefGroove PlainRock   The basic beat.
DefGroove PlainRockFill  With a fill.
"""


def test_a_style_reads_its_first_groove_its_bar_and_its_documented_tempo() -> None:
    style = parse_style("rock", ROCK)
    assert style is not None and style.usable
    assert (style.groove, style.beats, style.signature) == ("PlainRock", 4, (4, 4))
    assert stated_bpm(style.doc) == 120.0  # "1950s" is no tempo: 110 and 130 are
    assert parse_style("empty", "Time 4\n") is None


@pytest.mark.parametrize(
    ("change", "usable"),
    [
        (("TimeSig 4 4", "TimeSig 6 8"), False),  # four beats a bar said to be 6/8: the bars disagree
        (("TimeSig 4 4", ""), False),
        (("A plain rock beat", "A 2/4 beat written in 4, so double the tempo"), False),
        (("Time 4\nTimeSig 4 4", "Time 3\nTimeSig 3 4"), True),
    ],
)
def test_only_styles_whose_beat_is_their_notated_quarter_are_used(
    change: tuple[str, str], usable: bool
) -> None:
    style = parse_style("x", ROCK.replace(*change))
    assert style is not None and style.usable is usable


def test_a_song_fills_the_excerpt_at_its_tempo_the_same_way_every_time() -> None:
    style = parse_style("rock", ROCK.replace("Best at 110 to 130 bpm.", ""))
    assert style is not None and stated_bpm(style.doc) is None
    text = song(style)
    assert text == song(style)
    bpm = float(re.search(r"^Tempo (\S+)$", text, re.MULTILINE).group(1))  # type: ignore[union-attr]
    assert DRAWN_BPM[0] <= bpm <= DRAWN_BPM[1]
    assert "Groove PlainRock" in text and re.search(r"^RndSeed \d+$", text, re.MULTILINE)
    bars = [line for line in text.splitlines() if re.match(r"^\d+ ", line)]
    assert len(bars) * style.beats * 60.0 / bpm >= MAX_SECONDS


def test_the_library_is_read_by_file_name(tmp_path: Path) -> None:
    (tmp_path / "b.mma").write_text(ROCK)
    (tmp_path / "a.mma").write_text(ROCK.replace("PlainRock ", "Other "))
    (tmp_path / "c.mma").write_text(ROCK.replace("TimeSig 4 4", "TimeSig 6 8"))
    assert [s.name for s in styles(tmp_path)] == ["a", "b"]


def test_the_other_libraries_leave_out_copies_of_stdlib_and_load_their_own_file(tmp_path: Path) -> None:
    (tmp_path / "stdlib").mkdir()
    (tmp_path / "stdlib" / "rock.mma").write_text(ROCK)
    (tmp_path / "casio").mkdir()
    (tmp_path / "casio" / "Rock.mma").write_text(ROCK)  # a copy, whatever its case
    (tmp_path / "casio" / "disco.mma").write_text(ROCK.replace("PlainRock ", "Disco "))
    found = other_styles(tmp_path)
    assert [(s.name, s.use) for s in found] == [("casio-disco", "casio/disco")]
    text = song(found[0])
    assert text.splitlines()[0] == "Use casio/disco" and "Groove Disco" in text
    assert "Use " not in song(styles(tmp_path / "stdlib")[0])  # the mma split's songs are as they were


def test_the_unsigned_split_takes_four_beat_grooves_that_set_no_time_signature(tmp_path: Path) -> None:
    """MMA writes no time-signature event without `TimeSig`, and MIDI's default 4/4 from the start is a
    4-beat style's bar; a 3-beat one would be read as 4/4, so it is left out."""
    (tmp_path / "stdlib").mkdir()
    (tmp_path / "stdlib" / "rock.mma").write_text(ROCK)
    casio = tmp_path / "casio"
    casio.mkdir()
    unsigned = ROCK.replace("TimeSig 4 4\n", "")
    (casio / "pop.mma").write_text(unsigned.replace("PlainRock ", "Pop "))
    (casio / "waltz.mma").write_text(unsigned.replace("Time 4", "Time 3").replace("PlainRock ", "Waltz "))
    (casio / "signed.mma").write_text(ROCK.replace("PlainRock ", "Signed "))
    (casio / "rock.mma").write_text(unsigned)  # a stdlib stem
    found = other_styles(tmp_path, libs=("casio",), unsigned=True)
    assert [(s.name, s.groove, s.use) for s in found] == [("casio-pop", "Pop", "casio/pop")]
    assert [s.name for s in other_styles(tmp_path, libs=("casio",))] == ["casio-signed"]
