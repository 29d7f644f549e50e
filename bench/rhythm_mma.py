"""Accompaniment grooves as arrangers write them: the style library of MMA (Musical MIDI Accompaniment).

The game split is finished compositions; this split is the backing a band plays: drum kit, bass, chords and
arpeggios in the patterns of a style (rock, swing, latin, waltz, country, funk, march, ballad ...), each
style written by a musician as MMA's patterns. No network, constant or rule of ours has seen them.

Source: Debian's `mma` (21.09, GPL-2+: `/usr/share/doc/mma/copyright`), its `stdlib` style files; the
program writes the MIDI (Debian: `apt-get install mma`). Nothing of it is kept in the repo. The rules this
split is built and used by were written before it was built: `bench/runs/rhythm-mma-protocol-2026-12-25.txt`.

Each style file whose `Time N` and `TimeSig N 4` agree gives one track: its first groove, one chord a bar
from a progression drawn from the file's name, at the tempo its documentation states or else one drawn in
80–140 (where the quarter is the beat listeners take). A style documented as written at twice or three
times its notated tempo is left out: there the beat a listener taps is not the file's quarter. The MIDI is
rendered and scored as the game split's are (`bench.rhythm_game.build_one`): the truth is the file's grid.

Three splits, each under rules written before it was built (`bench/runs/rhythm-mma*-protocol-*.txt`):
`mma`, the stdlib files; `mma2`, the same rule on the six other libraries (alexis, casio, kara, pflib,
yamaha, zoom), less stdlib's stems; `mma3`, the casio and zoom files with four beats and no `TimeSig`
(MIDI's default 4/4 from the start is then their bar), less stdlib's stems. A groove of another library
is loaded by its file (`Use LIB/STEM`), as its name may be a stdlib groove's.
"""

from __future__ import annotations

import dataclasses
import hashlib
import random
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

from bench.rhythm_game import build_one
from bench.rhythm_set import CACHE, MAX_SECONDS, Track

SPLIT = "mma"
SPLIT2 = "mma2"
LIB = Path("/usr/share/mma/lib")
STDLIB = LIB / "stdlib"
SPLIT3 = "mma3"
OTHER_LIBS = ("alexis", "casio", "kara", "pflib", "yamaha", "zoom")
"""The libraries beside stdlib, by other arrangers: the mma2 split (its rules:
bench/runs/rhythm-mma2-protocol-2026-12-25.txt)."""
UNSIGNED_LIBS = ("casio", "zoom")
"""Libraries whose styles mostly set no `TimeSig`: their 4-beat grooves are the mma3 split (its rules:
bench/runs/rhythm-mma3-protocol-2026-12-25.txt)."""
DRAWN_BPM = (80.0, 140.0)
"""A style whose documentation states no tempo is played at a tempo drawn in this range [1/min]."""
STATED_BPM = (40.0, 208.0)
"""Numbers in this range near "bpm" or "tempo" in a style's documentation are its tempo [1/min]."""
NOT_AT_ITS_QUARTER = ("double", "2/4", "triple", "three times")
"""Words with which a style's documentation says it is written at a multiple of its notated tempo."""
PROGRESSIONS = (("I", "vi", "IV", "V"), ("I", "IV", "V", "IV"), ("ii", "V", "I", "I"), ("I", "V", "vi", "IV"))
KEYS = {
    "C": {"I": "C", "ii": "Dm", "IV": "F", "V": "G", "vi": "Am"},
    "F": {"I": "F", "ii": "Gm", "IV": "Bb", "V": "C", "vi": "Dm"},
    "G": {"I": "G", "ii": "Am", "IV": "C", "V": "D", "vi": "Em"},
    "D": {"I": "D", "ii": "Em", "IV": "G", "V": "A", "vi": "Bm"},
}
MMA_TIMEOUT_S = 120


@dataclass(frozen=True)
class Style:
    """What a style file says of itself."""

    name: str
    """The file's stem."""
    groove: str
    """Its first groove."""
    beats: int
    """Beats per bar (`Time`)."""
    signature: tuple[int, int] | None
    """`TimeSig`, where it is set."""
    doc: str
    use: str | None = None
    """The file the song loads first (`Use LIB/STEM`), where its groove is not stdlib's."""

    @property
    def usable(self) -> bool:
        """Its beat is the file's quarter note: Time and TimeSig agree, and the documentation does not say
        it is written at a multiple of its tempo."""
        agree = self.signature == (self.beats, 4) and 2 <= self.beats <= 7
        return agree and self.at_its_quarter

    @property
    def usable_unsigned(self) -> bool:
        """Four beats a bar and no TimeSig: MMA writes no time signature, and MIDI's default, 4/4 from the
        start, is the style's bar; the documentation does not say it is written at a multiple of its tempo."""
        return self.beats == 4 and self.signature is None and self.at_its_quarter

    @property
    def at_its_quarter(self) -> bool:
        doc = self.doc.lower()
        return not any(word in doc for word in NOT_AT_ITS_QUARTER)


def parse_style(name: str, text: str) -> Style | None:
    """A style file's first groove, bar length, time signature and documentation; None without a groove."""
    groove = re.search(r"^\s*DefGroove\s+(\S+)", text, re.MULTILINE | re.IGNORECASE)
    time = re.search(r"^\s*Time\s+(\d+)", text, re.MULTILINE | re.IGNORECASE)
    if groove is None or time is None:
        return None
    sig = re.search(r"^\s*TimeSig\s+(\d+)\s+(\d+)", text, re.MULTILINE | re.IGNORECASE)
    doc = re.search(r"^\s*Begin\s+Doc\s*$(.*?)^\s*End\s*$", text, re.MULTILINE | re.IGNORECASE | re.DOTALL)
    return Style(
        name=name,
        groove=groove.group(1),
        beats=int(time.group(1)),
        signature=(int(sig.group(1)), int(sig.group(2))) if sig else None,
        doc=" ".join(doc.group(1).split()) if doc else "",
    )


def stated_bpm(doc: str) -> float | None:
    """The tempo a style's documentation states: the mean of the numbers in STATED_BPM within 30 characters
    of "bpm" or "tempo" [1/min]; None where it states none."""
    found = []
    for m in re.finditer(r"\b\d{2,3}\b", doc):
        near = doc[max(0, m.start() - 30) : m.end() + 30].lower()
        value = float(m.group())
        if ("bpm" in near or "tempo" in near) and STATED_BPM[0] <= value <= STATED_BPM[1]:
            found.append(value)
    return sum(found) / len(found) if found else None


def song(style: Style) -> str:
    """The MMA song for one style: its tempo and groove, one chord a bar, as many bars as fill MAX_SECONDS
    (and two more, so the excerpt is cut inside the music)."""
    rng = random.Random(f"mma:{style.name}")
    bpm = stated_bpm(style.doc) or round(rng.uniform(*DRAWN_BPM), 1)
    progression = rng.choice(PROGRESSIONS)
    key = KEYS[rng.choice(sorted(KEYS))]
    bars = int(MAX_SECONDS * bpm / 60.0 / style.beats) + 2
    # MMA humanises each play (random velocity and timing); seeded, a split is the same at every build.
    lines = [f"RndSeed {rng.randrange(1, 1 << 30)}", f"Tempo {bpm:g}", f"Groove {style.groove}"]
    if style.use is not None:  # a groove of another library may share a stdlib groove's name
        lines.insert(0, f"Use {style.use}")
    lines += [f"{k + 1} {key[progression[k % len(progression)]]}" for k in range(bars)]
    return "\n".join(lines) + "\n"


def styles(root: Path = STDLIB, unsigned: bool = False) -> list[Style]:
    """Every usable style of the library, by file name (`unsigned`: the 4-beat ones that set no TimeSig)."""
    out = []
    for path in sorted(root.glob("*.mma")):
        style = parse_style(path.stem, path.read_text(errors="replace"))
        if style is not None and (style.usable_unsigned if unsigned else style.usable):
            out.append(style)
    return out


def other_styles(root: Path = LIB, libs: tuple[str, ...] = OTHER_LIBS, unsigned: bool = False) -> list[Style]:
    """Every usable style of the libraries beside stdlib, named LIB-STEM, less those whose stem is a stdlib
    file's (case-blind): a copy of music the mma split already holds."""
    taken = {path.stem.lower() for path in (root / "stdlib").glob("*.mma")}
    out = []
    for lib in libs:
        for style in styles(root / lib, unsigned):
            if style.name.lower() not in taken:
                name = f"{lib}-{style.name}"
                out.append(dataclasses.replace(style, name=name, use=f"{lib}/{style.name}"))
    return out


def split_styles(split: str) -> list[Style]:
    """The styles of the mma, mma2 or mma3 split."""
    if split == SPLIT:
        return styles()
    if split == SPLIT2:
        return other_styles()
    return other_styles(libs=UNSIGNED_LIBS, unsigned=True)


def midi_of(style: Style) -> bytes:
    """The style's song as MIDI, written by mma (kept in the cache by the song's text); raises
    subprocess.CalledProcessError where mma cannot write it."""
    return mma_midi(song(style))


def mma_midi(text: str) -> bytes:
    """An MMA song's MIDI, written by mma and kept in the cache by the song's text; raises
    subprocess.CalledProcessError where mma cannot write it."""
    kept = CACHE / "mma" / f"{hashlib.sha256(text.encode()).hexdigest()[:16]}.mid"
    if kept.is_file():
        return kept.read_bytes()
    exe = shutil.which("mma")
    if exe is None:
        raise RuntimeError("the mma split needs MMA to write its MIDI: apt-get install mma")
    with tempfile.TemporaryDirectory() as tmp:
        src, out = Path(tmp) / "song.mma", Path(tmp) / "song.mid"
        src.write_text(text)
        cmd = [exe, str(src), "-f", str(out)]
        subprocess.run(cmd, check=True, capture_output=True, timeout=MMA_TIMEOUT_S)
        kept.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out, kept)
        return out.read_bytes()


def build(split: str = SPLIT) -> list[Track]:
    """The mma, mma2 or mma3 split's tracks (rendered on first use, then read from the cache). In mma2 and
    mma3 a style mma cannot write a song for is left out and counted, not mended (their protocols)."""
    out = []
    failed = []
    for index, style in enumerate(split_styles(split)):
        try:
            midi = midi_of(style)
        except (subprocess.CalledProcessError, subprocess.TimeoutExpired):
            if split == SPLIT:
                raise
            failed.append(style.name)
            continue
        track = build_one(split, f"{split}-{style.name}", midi, index)
        if track is not None:
            out.append(track)
    if failed:
        print(f"{split}: mma wrote no song for {len(failed)} styles: {', '.join(failed)}", flush=True)
    return out


if __name__ == "__main__":
    import sys

    for t in build(sys.argv[1] if len(sys.argv) > 1 else SPLIT):
        print(t.split, t.meter, t.main_beats_per_bar, f"{t.tempo_bpm:6.1f}", t.tempo_kind, t.name)
