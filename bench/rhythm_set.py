"""The rhythm evaluation set: real scores rendered with FluidSynth, with the true beat grid from the score.

Material (all from music21's BSD-distributed corpus, none of it kept in the repo; the audio is rendered into
a cache on demand):
- string quartets, chorales and piano music with their own parts (Haydn, Mozart, Beethoven, Bach, Joplin…);
- fiddle tunes from Ryan's Mammoth Collection (jigs 6/8, slip jigs 9/8, waltzes 3/4, reels, hornpipes and
  polkas in 2/4 and 4/4), arranged for a small band (melody, bass on the bar, chords on the other beats,
  drums on some) the way a dance band plays them;
- a few tunes re-barred in 3/4, 5/4 and 7/8, meters the corpus's dance tunes lack.

Truth comes from the score, not from the audio: a beat is each beat of the measure's time signature
(dotted quarters in compound meters, as pretty_midi counts them), a downbeat is the start of each full
measure (a pickup bar has beats but no downbeat). Show time is the score's quarter offset mapped through the
tempo curve the piece is rendered at: steady, ramped (accelerando / ritardando) or stepped. A score with its
own parts starts at about the tempo its opening marks (a metronome mark, or a tempo word such as "Allegro"
read through music21's table), as a performance would; the tunes, and scores that mark none, at a tempo drawn
across the range their beat is played at.

Splits: `dev` (tuned on), `test` (printed beside dev in the last sweep, so no longer unseen), `fresh`
(`fresh_pieces`: O'Neill's 1850 tunes, the Essen folk songs and three songs; held out until it had been
scored twice, and since then tuned on like the others) and `holdout` (`holdout_pieces`: Aird's Airs, the
miscFolk books and works the classical training pool leaves out; scored twice, after which it no longer
judged alone) and `judge` (`judge_pieces`: other movements of the quartet composers, and tunes and songs of
O'Neill's book and the Essen collection from files no other split draws on; made before its first scoring,
and the split the goals were read from until it had judged three candidates) and `verdict`
(`verdict_pieces`: works of the classical training pool set aside before the network was trained on marked
tempi, and tunes of the two folk books from files no other split draws on).

Debian's planetblupi and openttd-openmsx music is kept out of this set on purpose: it is the independent
evaluation.
"""

from __future__ import annotations

import hashlib
import json
import random
import shutil
import subprocess
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

CACHE = Path(__file__).resolve().parent.parent / ".wow" / "rhythm-set"
SOUNDFONTS = ("/usr/share/sounds/sf2/FluidR3_GM.sf2", "/usr/share/sounds/sf2/TimGM6mb.sf2")
SR_HZ = 44100
MAX_SECONDS = 40.0
SET_VERSION = 10
"""Bump when the builder changes, so cached renders are redone."""

CLASSICAL = [
    "haydn/opus74no1/movement1.mxl",
    "haydn/opus74no1/movement3.mxl",
    "mozart/k80/movement1.mxl",
    "mozart/k80/movement3.mxl",
    "mozart/k155/movement1.mxl",
    "beethoven/opus18no1/movement3.mxl",
    "beethoven/opus18no1/movement4.mxl",
    "joplin/maple_leaf_rag.mxl",
    "bach/bwv66.6.mxl",
    "bach/bwv846.mxl",
    "schumann_robert/opus48no2.mxl",
    "leadSheet/berlinAlexandersRagtime.mxl",
    "corelli/opus3no1/1grave.xml",
    "handel/rinaldo/lascia_chio_pianga.mxl",
    "schubert/Lindenbaum.xml",
]
TUNE_KINDS = {"Jig": 6, "Slipjig": 3, "Reel": 6, "Hornpipe": 4, "Strathspey": 3, "Clog": 2}
REBARS = {3: 5, 5: 2, 7: 2}
"""Odd or missing meters: so many reels re-barred in each numerator."""


@dataclass(frozen=True)
class Track:
    name: str
    split: str
    """'dev' tracks may be looked at while tuning; 'test' tracks are only ever scored."""
    audio: str
    beats_s: list[float]
    downbeats_s: list[float]
    beats_per_bar: list[int]
    """Per downbeat, the bar's beat count (compound meters count dotted quarters)."""
    meter: str
    tempo_bpm: float
    """Median true tempo [1/min]."""
    tempo_kind: str
    tempo_source: str = "drawn"
    """'marked': played at about the score's own metronome mark or tempo word; 'drawn': at a tempo drawn
    across the range its beat is played at; 'midi': the MIDI file's own tempo map (bench/rhythm_game.py);
    'project': an LMMS project's own tempo (bench/rhythm_lmms.py)."""
    meter_stated: bool = True
    """False where the bars are the MIDI standard's default 4/4, the file stating no time signature."""

    @property
    def main_beats_per_bar(self) -> int:
        """The bar length that holds the most beats, as the estimate's is counted (a score that opens with
        13 bars of 4 and goes on with 15 bars of 3 plays 52 beats in 4 and 45 in 3)."""
        per_beat = np.repeat(self.beats_per_bar or [4], self.beats_per_bar or [4])
        values, counts = np.unique(per_beat, return_counts=True)
        return int(values[np.argmax(counts)])


@dataclass(frozen=True)
class CacheEntry:
    """One track's place in the render cache: `<key>.json` holds its Track, or null when it is left out;
    its renders sit beside it as `<key>.<suffix>`. The key hashes what the track is made from."""

    key: str

    @classmethod
    def of(cls, tag: str, body: bytes) -> CacheEntry:
        return cls(hashlib.sha256(tag.encode() + body).hexdigest()[:12])

    def path(self, suffix: str) -> Path:
        return CACHE / f"{self.key}.{suffix}"

    def load(self) -> tuple[bool, Track | None]:
        """(whether the track was built before, and the track, None if it was left out)."""
        meta = self.path("json")
        if not meta.exists():
            CACHE.mkdir(parents=True, exist_ok=True)
            return False, None
        data = json.loads(meta.read_text())
        return True, (Track(**data) if data else None)

    def store(self, track: Track | None) -> Track | None:
        self.path("json").write_text(json.dumps(asdict(track)) if track is not None else "null")
        return track


# ---- tempo curves ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TempoCurve:
    """Beat tempo as a function of score position: steady, a linear ramp or one step."""

    quarter_bpm: float
    kind: str = "steady"
    ratio: float = 1.0
    """The tempo at the end (ramp) or after the step, as a multiple of the start."""
    span_q: float = 1.0

    def seconds(self, q: np.ndarray) -> np.ndarray:
        grid = np.linspace(0.0, max(self.span_q, float(np.max(q, initial=0.0))) + 1.0, 20001)
        frac = np.clip(grid / self.span_q, 0.0, 1.0)
        if self.kind == "ramp":
            bpm = self.quarter_bpm * (1.0 + (self.ratio - 1.0) * frac)
        elif self.kind == "step":
            bpm = self.quarter_bpm * np.where(frac < 0.5, 1.0, self.ratio)
        else:
            bpm = np.full_like(grid, self.quarter_bpm)
        dt = np.diff(grid) * 60.0 / bpm[:-1]
        t = np.concatenate([[0.0], np.cumsum(dt)])
        return np.interp(q, grid, t)


# ---- scores -------------------------------------------------------------------------------------------
def _measures(score):  # type: ignore[no-untyped-def]
    """(offset, left padding, sounding length, time signature) per measure [quarters]. A measure before the
    first time signature (some ABC tunes open with one) takes the first signature."""
    import music21 as m21

    part = score.parts[0] if score.parts else score
    rows = []
    for m in part.getElementsByClass(m21.stream.Measure):
        bar_q = float(m.barDuration.quarterLength) - float(m.paddingRight)
        rows.append(
            [float(m.offset), float(m.paddingLeft), bar_q, m.getContextByClass(m21.meter.TimeSignature)]
        )
    first = next((r[3] for r in rows if r[3] is not None), m21.meter.TimeSignature("4/4"))
    for r in rows:
        if r[3] is None:
            r[3] = first
    return [tuple(r) for r in rows]


@dataclass(frozen=True)
class ScoreGrid:
    """A score's beats and bars [quarters; score position], and where a repeat of it starts."""

    beats_q: list[float]
    downs_q: list[float]
    counts: list[int]
    """Per downbeat, the bar's beat count."""
    meter: str
    end_q: float
    loop_from_q: float
    """Where the score is taken up again when it is played once more: at its first full bar, less what its
    last bar lacks (so a last bar that the pickup completes is completed by it), so that the bars run on."""

    def plays(self, q: float, rep: int) -> bool:
        """Whether score position q [quarters] sounds in the rep-th playing (the first plays it all)."""
        return rep == 0 or q >= self.loop_from_q - 1e-6

    def looped(self, times_q: list[float], reps: int) -> list[float]:
        """Positions in the score played reps times: all of the first time, then from loop_from_q on."""
        period = self.end_q - self.loop_from_q
        return [t + r * period for r in range(reps) for t in times_q if self.plays(t, r)]

    def looped_bars(self, reps: int) -> tuple[list[float], list[int]]:
        """Downbeats and their bars' beat counts in the score played reps times."""
        period = self.end_q - self.loop_from_q
        bars = {
            round(d + r * period, 6): c
            for r in range(reps)
            for d, c in zip(self.downs_q, self.counts, strict=True)
            if self.plays(d, r)
        }
        return list(bars), list(bars.values())


@dataclass
class Bar:
    """One bar as the score lays it out [quarters; score position]: where its first beat falls and the spans
    of it that sound, one per measure it is written in (a bar that a repeat sign splits is written in two).
    A pickup, or a part of a bar written on its own, starts before its first span and has no downbeat."""

    start_q: float
    count: int
    """Its beats per bar, by the time signature it starts in."""
    down: bool
    spans: list[tuple[float, float, Any]] = field(default_factory=list)
    """(from, to, time signature) per measure [quarters]."""

    @property
    def filled_q(self) -> float:
        """How much of the bar the score has laid out, the silent lead of a pickup included [quarters]."""
        return self.spans[0][0] - self.start_q + sum(b - a for a, b, _ in self.spans)

    def beat_slots(self) -> list[tuple[int, float]]:
        """(index in the bar, position) of each of its beats that sounds [quarters]."""
        out = []
        for lo, hi, ts in self.spans:
            beat_q = float(ts.beatDuration.quarterLength)
            for k in range(int(ts.beatCount)):
                q = self.start_q + k * beat_q
                if lo - 1e-6 <= q < hi - 1e-6:
                    out.append((k, q))
        return out


def walk_bars(score) -> list[Bar]:  # type: ignore[no-untyped-def]
    """The score's bars, as they run on through bar lines, which a MIDI file does not have: a measure that
    continues an unfinished bar (a split bar's second part) is part of it, a short first measure is a pickup.
    The evaluation's truth and the band that accompanies a tune both walk the score this way, so the band's
    bass and chords fall on the beats the truth counts."""
    rows = _measures(score)
    bars: list[Bar] = []
    for i, (offset, pad, _bar_q, ts) in enumerate(rows):
        full = float(ts.barDuration.quarterLength)
        length = _sounding_q(rows, i)
        span = (offset, offset + length, ts)
        current = bars[-1] if bars else None
        if pad > 1e-6 or (current is None and length < full - 1e-6):
            start = offset - (full - length)
            if current is not None and abs(start - current.start_q) < 1e-6:
                current.spans.append(span)
            else:
                bars.append(Bar(start, int(ts.beatCount), False, [span]))
        elif current is None or not (
            current.filled_q < full - 1e-6 and current.filled_q + length <= full + 1e-6
        ):
            bars.append(Bar(offset, int(ts.beatCount), True, [span]))
        else:
            current.spans.append(span)
    return bars


def score_grid(score) -> ScoreGrid:  # type: ignore[no-untyped-def]
    """Beats and downbeats in quarter lengths from a score's bars (`walk_bars`), the score's length and its
    loop point [quarters]. A pickup has beats and no downbeat; a split bar's second part has no downbeat and
    its beats continue the first part's, as pretty_midi counts them from the MIDI file."""
    bars = walk_bars(score)
    spans = [s for bar in bars for s in bar.spans]
    # Repeat endings can overlap in offset: keep one beat per position, in order.
    beats = sorted({round(q, 6) for bar in bars for _k, q in bar.beat_slots()})
    marked = dict(sorted({round(b.start_q, 6): b.count for b in bars if b.down}.items()))
    downs, counts = list(marked), list(marked.values())
    meters = [ts.ratioString for _lo, _hi, ts in spans]
    main = max(set(meters), key=meters.count) if meters else "4/4"
    end_q = spans[-1][1] if spans else 0.0
    full = float(spans[-1][2].barDuration.quarterLength) if spans else 4.0
    filled = bars[-1].filled_q if bars else 0.0
    lacking = full - filled if 1e-6 < filled < full - 1e-6 else 0.0
    loop_from = max((downs[0] if downs else 0.0) - lacking, 0.0)
    return ScoreGrid(beats, downs, counts, main, end_q, loop_from)


def _sounding_q(rows, i: int) -> float:  # type: ignore[no-untyped-def]
    """How long measure i sounds [quarters]: its bar less its paddings, or less when the next measure starts
    sooner (a tune book's parser may not pad a bar that a repeat sign splits)."""
    offset, pad, bar_q, _ts = rows[i]
    nominal = bar_q - pad
    if i + 1 < len(rows):
        gap = rows[i + 1][0] - offset
        if 1e-6 < gap < nominal:
            return float(gap)
    return float(nominal)


# ---- arrangement of melody-only tunes -------------------------------------------------------------------
@dataclass(frozen=True)
class BandBar:
    """A bar for the band to play: its beats that sound and the melody's pitches in it."""

    slots: list[tuple[int, float]]
    """(index in the bar, position) per beat [quarters; score position]."""
    beat_q: float
    count: int
    """Its beats per bar."""
    length_q: float
    """From its first beat to where it stops sounding [quarters]."""
    pitches: list[int]
    """Sorted MIDI pitches of the melody's notes in it."""


def band_bars(score) -> list[BandBar]:  # type: ignore[no-untyped-def]
    """The bars from the first downbeat on that have melody notes, for an accompaniment (the band does not
    play under the pickup)."""
    melody = score.parts[0] if score.parts else score
    notes = list(melody.flatten().notes)
    bars = walk_bars(score)
    first = next((i for i, b in enumerate(bars) if b.down), len(bars))
    out = []
    for bar in bars[first:]:
        inside = [
            n for n in notes if any(lo - 1e-6 <= float(n.offset) < hi - 1e-6 for lo, hi, _ in bar.spans)
        ]
        slots = bar.beat_slots()
        if inside and slots:
            ts = bar.spans[0][2]
            out.append(
                BandBar(
                    slots,
                    float(ts.beatDuration.quarterLength),
                    bar.count,
                    bar.spans[-1][1] - bar.start_q,
                    sorted({p.midi for n in inside for p in n.pitches}),
                )
            )
    return out


def band_arrangement(score, rng: random.Random, drums: bool):  # type: ignore[no-untyped-def]
    """Melody plus a bass note on each bar, the bar's notes as chords on its other beats, and maybe drums."""
    import music21 as m21

    melody = score.parts[0] if score.parts else score
    bass = m21.stream.Part()
    chords = m21.stream.Part()
    kit = m21.stream.Part()
    for bar in band_bars(score):
        root = bar.pitches[0] % 12
        triad = sorted({60 + (p % 12) for p in bar.pitches[:3]})
        for k, at in bar.slots:
            if k == 0:
                b = m21.note.Note(36 + root, quarterLength=bar.beat_q * 0.9)
                b.volume.velocity = 100
                bass.insert(at, b)
            else:
                c = m21.chord.Chord(triad, quarterLength=bar.beat_q * 0.6)
                c.volume.velocity = 62
                chords.insert(at, c)
            if drums:
                hit = 36 if k == 0 else (38 if k % 2 == 1 else 42)
                d = m21.note.Note(hit, quarterLength=0.25)
                d.volume.velocity = 110 if k == 0 else 80
                kit.insert(at, d)
    parts = [("melody", melody, rng.choice([73, 40, 22, 0, 71])), ("bass", bass, rng.choice([32, 33, 43]))]
    parts.append(("chords", chords, rng.choice([0, 24, 4, 48])))
    if drums:
        parts.append(("drums", kit, -1))
    return parts


def rebar(score, numerator: int):  # type: ignore[no-untyped-def]
    """The tune's notes re-barred in numerator/8 or numerator/4: an odd meter the corpus lacks."""
    import music21 as m21

    flat = score.parts[0].flatten().notes if score.parts else score.flatten().notes
    part = m21.stream.Part()
    denominator = 8 if numerator == 7 else 4
    part.insert(0, m21.meter.TimeSignature(f"{numerator}/{denominator}"))
    for n in flat:
        part.insert(float(n.offset), n)
    out = m21.stream.Score()
    out.insert(0, part.makeMeasures())
    return out


# ---- rendering --------------------------------------------------------------------------------------------
def _program_parts(score, rng: random.Random):  # type: ignore[no-untyped-def]
    programs = [40, 40, 41, 42, 0, 52, 19, 24]
    return [
        (f"p{i}", p, programs[i % len(programs)] if i else rng.choice([40, 0, 73]))
        for i, p in enumerate(score.parts)
    ]


def write_midi(
    parts,
    curve: TempoCurve,
    path: Path,
    rng: random.Random,
    max_q: float,
    grid: ScoreGrid,
    start_q: float = 0.0,
) -> None:  # type: ignore[no-untyped-def]
    """Every part's notes at their true seconds (with a little human timing), one instrument per part; the
    score is played again (from grid.loop_from_q) until max_q. The excerpt starts at score position
    start_q, which the tempo curve's zero stands for [quarters]."""
    import pretty_midi

    pm = pretty_midi.PrettyMIDI(resolution=960, initial_tempo=120.0)
    period_q = grid.end_q - grid.loop_from_q
    reps = int(np.ceil(max_q / period_q)) + 1 if period_q > 0 else 1
    for _name, part, program in parts:
        inst = pretty_midi.Instrument(program=max(program, 0), is_drum=program < 0)
        notes = list(part.flatten().notes)
        todo = []
        for rep, n in ((r, n) for r in range(reps) for n in notes):
            if not grid.plays(float(n.offset), rep):
                continue
            q0 = float(n.offset) + rep * period_q
            if start_q <= q0 < max_q:
                q1 = min(q0 + max(float(n.quarterLength), 0.1), max_q + 1.0)
                todo.append((q0 - start_q, q1 - start_q, n))
        # One pass through the tempo curve for every note (it integrates the curve on a fine grid).
        secs = curve.seconds(np.array([[q0, q1] for q0, q1, _ in todo]).reshape(-1)).reshape(-1, 2)
        for (t0, t1), (_q0, _q1, n) in zip(secs, todo, strict=True):
            jitter = rng.gauss(0.0, 0.006)
            vel = int(np.clip((n.volume.velocity or 80) + rng.randint(-8, 8), 30, 127))
            for p in n.pitches:
                start = max(0.0, t0 + jitter)
                inst.notes.append(pretty_midi.Note(vel, int(p.midi), start, max(t1 + jitter, start + 0.05)))
        if inst.notes:
            pm.instruments.append(inst)
    pm.write(str(path))


def render(midi: Path, wav: Path, soundfont: str) -> None:
    fluidsynth = shutil.which("fluidsynth")
    if fluidsynth is None:
        raise RuntimeError(
            "fluidsynth is not installed (Debian: apt-get install fluidsynth fluid-soundfont-gm)"
        )
    if not Path(soundfont).exists():
        # fluidsynth renders silence without one, which would score as "no pulse" rather than fail.
        raise RuntimeError(
            f"{soundfont} is missing (Debian: apt-get install fluid-soundfont-gm timgm6mb-soundfont)"
        )
    subprocess.run(
        [fluidsynth, "-ni", "-q", "-g", "0.6", "-r", str(SR_HZ), "-F", str(wav), soundfont, str(midi)],
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


# ---- marked tempi ---------------------------------------------------------------------------------------
EXTRA_TEMPO_WORDS = {
    "allegro molto": 144,
    "allegro assai": 144,
    "allegro vivace": 150,
    "allegro non troppo": 120,
    "allegro ma non troppo": 120,
    "nicht schnell": 76,
    "mässig": 92,
    "massig": 92,
    "mäßig": 92,
    "tranquillo": 60,
    "marcia": 112,
    "menuetto": 126,
    "minuetto": 126,
}
"""Tempo words the corpus's scores use that music21's table (`music21.tempo.defaultTempoValues`) lacks, or
reads wrongly by its parts ("nicht schnell" is not "schnell") [beats/min]."""
LONG_BEAT_FACTOR = 2.0 / 3.0
"""A tempo word names the pace of a quarter-note beat; a dotted-quarter (compound) or half-note (alla breve)
beat holds more of the music's motion and is counted at about two thirds of that number."""
BEAT_RANGE_BPM = (40.0, 208.0)
"""The beat tempi a rendered score may play, its marked ones included [beats/min]: within what a listener
taps. One tempo for a whole excerpt must not play the quarter-note beats of an Allegro in 4/4 at twice the
pace its alla-breve introduction took (Beethoven's op. 132 opens with nine bars of 2/2)."""


def _tempo_words() -> list[tuple[str, float]]:
    """Every known tempo word, longest first, so that "allegro moderato" wins over "allegro"."""
    import music21 as m21

    words = {**m21.tempo.defaultTempoValues, **EXTRA_TEMPO_WORDS}
    return sorted(((w, float(v)) for w, v in words.items()), key=lambda wv: -len(wv[0]))


def tempo_word_bpm(text: str) -> float | None:
    """The quarter-beat tempo a tempo word ("Allegro molto.", "Nicht schnell") stands for [1/min], or None."""
    norm = " ".join("".join(c if c.isalpha() or c.isspace() else " " for c in text.lower()).split())
    padded = f" {norm} "
    for word, bpm in _tempo_words():
        if f" {word} " in padded:
            return bpm
    return None


@dataclass(frozen=True)
class TempoMark:
    offset_q: float
    """Where the score marks it [quarters; score position]."""
    bpm: float
    """The beat tempo it asks for [beats/min]."""
    metronome: bool
    """A metronome mark (a number), not a tempo word."""


def tempo_marks(score, beat_q: float) -> list[TempoMark]:  # type: ignore[no-untyped-def]
    """Every metronome mark and known tempo word of the score, in score order, as beat tempi; beat_q is its
    time signature's beat [quarters]. A tempo word on a long beat is counted at LONG_BEAT_FACTOR."""
    import music21 as m21

    kinds = [m21.tempo.MetronomeMark, m21.tempo.TempoText, m21.expressions.TextExpression]
    out = []
    for e in score.recurse().getElementsByClass(kinds):
        offset_q = float(e.getOffsetInHierarchy(score))
        if isinstance(e, m21.tempo.MetronomeMark):
            if e.number and not e.numberImplicit:
                referent_q = float(e.referent.quarterLength) if e.referent else 1.0
                out.append(TempoMark(offset_q, _in_range(float(e.number) * referent_q / beat_q), True))
            continue
        text = e.text if isinstance(e, m21.tempo.TempoText) else e.content
        bpm = tempo_word_bpm(text) if isinstance(text, str) else None
        if bpm is not None:
            out.append(
                TempoMark(offset_q, _in_range(bpm * (LONG_BEAT_FACTOR if beat_q > 1.2 else 1.0)), False)
            )
    return out


def marked_beat_bpm(score, beat_q: float) -> float | None:  # type: ignore[no-untyped-def]
    """The beat tempo the score's opening asks for [beats/min], or None where it marks none: a metronome
    mark in its first two bars, else a tempo word there. beat_q is its time signature's beat [quarters]."""
    bars = walk_bars(score)
    until_q = bars[2].start_q if len(bars) > 2 else float("inf")
    opening = [m for m in tempo_marks(score, beat_q) if m.offset_q < until_q - 1e-6]
    chosen = next((m for m in opening if m.metronome), opening[0] if opening else None)
    return chosen.bpm if chosen else None


def mark_in_force(marks: Sequence[TempoMark], at_q: float) -> float | None:
    """The beat tempo the last mark at or before score position at_q asks for [beats/min], or None."""
    before = [m for m in marks if m.offset_q <= at_q + 1e-6]
    return max(before, key=lambda m: m.offset_q).bpm if before else None


def _in_range(bpm: float) -> float:
    return float(np.clip(bpm, *BEAT_RANGE_BPM))


# ---- the set --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Piece:
    name: str
    source: str
    arrange: str
    """'score' (its own parts), 'band', 'band+drums', 'rebar5' or 'rebar7'."""


def pieces() -> list[Piece]:
    from music21 import corpus

    out = [Piece(Path(p).with_suffix("").as_posix().replace("/", "-"), p, "score") for p in CLASSICAL]
    root = Path(corpus.__file__).parent / "ryansMammoth"
    names = sorted(p.name for p in root.glob("*.abc"))
    rng = random.Random(20261215)
    for kind, count in TUNE_KINDS.items():
        matches = [n for n in names if n.removesuffix(".abc").endswith(kind)]
        if kind == "Jig":
            matches = [n for n in matches if not n.removesuffix(".abc").lower().endswith("slipjig")]
        for i, n in enumerate(rng.sample(matches, min(count, len(matches)))):
            arrange = "band+drums" if i % 2 == 0 else "band"
            out.append(Piece(n.removesuffix(".abc"), f"ryansMammoth/{n}", arrange))
    reels = [n for n in names if n.removesuffix(".abc").endswith("Reel")]
    for numerator, count in REBARS.items():
        for n in rng.sample(reels, count):
            out.append(
                Piece(f"{n.removesuffix('.abc')}-in-{numerator}", f"ryansMammoth/{n}", f"rebar{numerator}")
            )
    return out


def _tempo(piece: Piece, ts_beat_q: float, rng: random.Random, marked_bpm: float | None = None) -> TempoCurve:
    """The curve a piece is played at: about its marked beat tempo where it has one (within ±10 %, as
    performances differ), else one drawn across the range its beat is played at."""
    if marked_bpm is not None:
        beat_bpm = marked_bpm * rng.uniform(0.9, 1.1)
    else:
        beat_bpm = rng.uniform(50, 130) if ts_beat_q > 1.2 else rng.uniform(66, 200)
    kind = rng.choices(["steady", "ramp", "step"], [0.6, 0.25, 0.15])[0]
    ratio = rng.uniform(0.85, 1.15) if kind != "steady" else 1.0
    return TempoCurve(quarter_bpm=beat_bpm * ts_beat_q, kind=kind, ratio=ratio)


FRESH_SONGS = (
    "leadSheet/fosterBrownHair.mxl",
    "liliuokalani/aloha_oe.mxl",
    "johnson_j_r/lift_every_voice.mxl",
)
FRESH_TUNES = (
    ("essenFolksong/han2.abc#317", "band+drums"),
    ("oneills1850/0626-0635.abc#634", "band"),
    ("essenFolksong/zuccal0.abc#381", "band+drums"),
    ("essenFolksong/han1.abc#46", "band"),
    ("essenFolksong/boehme20.abc#263", "band+drums"),
    ("oneills1850/0201-0300.abc#215", "band"),
    ("essenFolksong/dva0.abc#41", "band+drums"),
    ("essenFolksong/erk30.abc#143", "band"),
    ("essenFolksong/lux.abc#317", "band+drums"),
    ("essenFolksong/boehme10.abc#96", "band"),
    ("essenFolksong/erk10.abc#497", "band+drums"),
    ("essenFolksong/fink0.abc#556", "band"),
    ("essenFolksong/erk10.abc#26", "band+drums"),
    ("essenFolksong/ballad80.abc#55", "band"),
    ("oneills1850/0900-0950.abc#913", "band+drums"),
    ("essenFolksong/erk20.abc#74", "band"),
    ("oneills1850/0101-0200.abc#142", "band+drums"),
    ("oneills1850/1276-1375.abc#1312", "band+drums"),
    ("oneills1850/1476-1555.abc#1492", "band"),
)
"""Tunes of O'Neill's 1850 book and the Essen folk songs that keep one time signature: four each in 2/4, 3/4,
4/4 and 6/8, one in 9/8 and two in 2/2, drawn once at random (seed 20261218) and fixed here, so the split does
not hang on parsing both books (ten minutes)."""


def fresh_pieces() -> list[Piece]:
    """The fresh split: music from corpora that neither the network's training (bench/rhythm_train.py) nor
    the dev/test tuning ever touched — O'Neill's 1850 tune book and the Essen folk songs, arranged for the
    band, and three songs with their own parts. It was scored only after the tracker's constants were
    chosen on dev and test; it is the set's closest stand-in for "music the project has never seen"."""
    out = [Piece(Path(p).with_suffix("").as_posix().replace("/", "-"), p, "score") for p in FRESH_SONGS]
    for src, arrange in FRESH_TUNES:
        out.append(Piece(src.replace("/", "-").replace(".abc#", "-"), src, arrange))
    return out


HOLDOUT_SCORES = (
    "cpebach/h186.mxl",
    "beach/prayer_of_a_tired_child.musicxml",
    "chopin/mazurka06-2.krn",
    "weber/concertino_clarinet.mxl",
    "schumann_clara/polonaise_op1n1.mxl",
    "schumann_robert/opus41no1/movement2.mxl",
    "beethoven/opus59no2/movement1.mxl",
    "haydn/opus1no1/movement2.mxl",
    "mozart/k458/movement2.mxl",
)
"""Works with their own parts, one drawn at random (seed 20261219) per composer of the training's optional
classical pool (`bench/rhythm_train.py`, CLASSICAL_DIRS), which leaves them out. Verdi's only work, "La
donna è mobile", is in 3/8, one beat to the bar, a meter no tracker reports: C. P. E. Bach's h186 (the
pool's only work of his) stands in for it."""
HOLDOUT_TUNES = (
    "airdsAirs/book4.abc#684",
    "miscFolk/northumbrianminstrelsyopus.abc#39",
    "miscFolk/americanfifeopus.abc#29",
    "airdsAirs/book4.abc#633",
    "miscFolk/northumbrianminstrelsyopus.abc#6",
    "airdsAirs/book5.abc#868",
    "airdsAirs/book5.abc#872",
    "airdsAirs/book5.abc#886",
    "airdsAirs/book6.abc#1122",
    "airdsAirs/book5.abc#923",
    "airdsAirs/book3.abc#474",
    "airdsAirs/book5.abc#895",
    "airdsAirs/book5.abc#943",
    "airdsAirs/book5.abc#884",
    "airdsAirs/book6.abc#1051",
    "airdsAirs/book1.abc#36",
    "airdsAirs/book2.abc#384",
    "miscFolk/northumbrianminstrelsyopus.abc#117",
    "airdsAirs/book3.abc#517",
    "airdsAirs/book5.abc#848",
    "airdsAirs/book4.abc#736",
    "airdsAirs/book2.abc#290",
)
"""Tunes of Aird's Airs and music21's two miscFolk books (American fife tunes, Northumbrian minstrelsy) that
keep one time signature: four in 2/4, five in 3/4, four in 4/4, four in 6/8, two each in 9/8 and 2/2, one in
12/8, drawn once at random (seed 20261219) and fixed here."""


def holdout_pieces() -> list[Piece]:
    """The holdout split, made after the fresh split had been looked at twice: corpora that no other split,
    no training and no tuning has touched (Aird's Airs, the miscFolk books, and works the classical training
    pool leaves out), in the band arrangements and with their own parts. It is scored only to judge weights
    and constants already chosen on the other three splits."""
    out = [Piece(Path(p).with_suffix("").as_posix().replace("/", "-"), p, "score") for p in HOLDOUT_SCORES]
    for i, src in enumerate(HOLDOUT_TUNES):
        name = src.replace("/", "-").replace(".abc#", "-")
        out.append(Piece(name, src, "band+drums" if i % 2 == 0 else "band"))
    return out


JUDGE_SCORES = (
    "mozart/k80/movement2.mxl",
    "mozart/k458/movement3.mxl",
    "beethoven/opus18no3.mxl",
    "schumann_robert/opus41no1/movement5.mxl",
    "beethoven/opus18no5.mxl",
    "schumann_robert/dichterliebe_no2.xml",
    "beethoven/opus59no1/movement1.mxl",
    "beethoven/opus59no1/movement4.mxl",
    "beethoven/opus59no3/movement4.mxl",
    "schumann_robert/opus41no1/movement4.mxl",
    "beethoven/opus133.mxl",
    "haydn/opus1no1/movement5.mxl",
)
"""Twelve movements of Beethoven, Haydn, Mozart and Robert Schumann that no other split holds, drawn once at
random (seed 20261223) from the 42 the corpus has."""
JUDGE_TUNES = (
    "oneills1850/1577-1624.abc#1610",
    "oneills1850/1556-1576.abc#1563",
    "essenFolksong/ballad40.abc#56",
    "oneills1850/1625-1700.abc#1629",
    "essenFolksong/ballad50.abc#166",
    "essenFolksong/ballad50.abc#149",
    "essenFolksong/ballad40.abc#127",
    "essenFolksong/ballad50.abc#13",
    "oneills1850/0550-0625.abc#600",
    "essenFolksong/irl.abc#26",
    "oneills1850/0401-0486.abc#445",
    "essenFolksong/ballad10.abc#93",
    "essenFolksong/lot.abc#164",
    "essenFolksong/altdeu20.abc#42",
    "essenFolksong/ballad70.abc#64",
    "oneills1850/1625-1700.abc#1676",
    "essenFolksong/altdeu10.abc#303",
    "essenFolksong/altdeu20.abc#147",
    "essenFolksong/lot.abc#497",
    "oneills1850/0759-0810.abc#801",
    "oneills1850/0759-0810.abc#797",
    "oneills1850/0811-0899.abc#816",
    "essenFolksong/ballad20.abc#51",
    "oneills1850/0951-0981.abc#970",
    "oneills1850/0301-0350.abc#342",
    "oneills1850/1116-1135_ml.abc#1131",
    "oneills1850/0401-0486.abc#409",
    "oneills1850/1710-1750.abc#1729",
    "oneills1850/1781-1800.abc#1782",
    "essenFolksong/ballad30.abc#93",
    "oneills1850/0401-0486.abc#450",
    "oneills1850/0550-0625.abc#570",
)
"""Tunes of O'Neill's 1850 book and the Essen folk songs from files that the fresh split does not draw on,
each with one time signature (read off the ABC text: one M: field, no inline change): six in 2/4, seven in
3/4, six in 4/4, six in 6/8, two in 9/8, two in C|, one in 2/2 and two in C, drawn once at random (seed
20261223)."""


def judge_pieces() -> list[Piece]:
    """The judge split, made after the holdout split had been scored twice: music that no split, no
    training and no tuning has touched (other movements of the quartet composers, other tunes and songs of
    the two folk books). It is scored only to judge weights and constants chosen on the other splits; the
    goals are read from it and from the verdict split."""
    return _scores_and_tunes(JUDGE_SCORES, JUDGE_TUNES)


def _scores_and_tunes(scores: tuple[str, ...], tunes: tuple[str, ...]) -> list[Piece]:
    """Works with their own parts, then tunes in the band arrangements, with and without drums in turn."""
    out = [Piece(Path(p).with_suffix("").as_posix().replace("/", "-"), p, "score") for p in scores]
    for i, src in enumerate(tunes):
        name = src.replace("/", "-").replace(".abc#", "-")
        out.append(Piece(name, src, "band+drums" if i % 2 == 0 else "band"))
    return out


VERDICT_SCORES = (
    "beethoven/opus132.mxl",
    "beethoven/opus59no2/movement2.mxl",
    "beethoven/opus74.mxl",
    "schumann_clara/opus17/movement3.xml",
    "schumann_robert/opus41no1/movement1.mxl",
    "haydn/opus1no1/movement4.mxl",
    "beethoven/opus18no1/movement2.krn",
    "haydn/opus1no1/movement1.mxl",
    "mozart/k458/movement1.mxl",
    "beethoven/opus18no4.mxl",
    "beethoven/opus18no1/movement1.mxl",
    "mozart/k155/movement2.mxl",
)
"""Twelve works with their own parts drawn once at random (seed 2026122302) from the training's optional
classical pool (`bench/rhythm_train.py`), which from then on leaves them out."""
VERDICT_TUNES = (
    "oneills1850/1701-1780.abc#1748",
    "essenFolksong/kinder0.abc#94",
    "oneills1850/0626-0700.abc#694",
    "essenFolksong/kinder0.abc#192",
    "essenFolksong/folkHaydn.abc#49",
    "essenFolksong/kinder0.abc#130",
    "oneills1850/0001-0050.abc#38",
    "essenFolksong/erk5.abc#20",
    "essenFolksong/folkHaydn.abc#16",
    "oneills1850/0351-0400.abc#383",
    "essenFolksong/ballad60.abc#51",
    "essenFolksong/ballad60.abc#85",
    "oneills1850/0732-0758_bs.abc#743",
    "essenFolksong/kinder0.abc#160",
    "oneills1850/0626-0700.abc#656",
    "oneills1850/0981-1000.abc#983",
    "oneills1850/0051-0100.abc#63",
    "oneills1850/1136-1175.abc#1144",
    "oneills1850/1136-1175.abc#1154",
    "oneills1850/1176-1275.abc#1250",
    "oneills1850/1176-1275.abc#1231",
    "oneills1850/1556-1624.abc#1591",
    "essenFolksong/erk5.abc#26",
)
"""Tunes of O'Neill's book and the Essen collection from files that neither the fresh nor the judge split
draws on, each with one time signature (one M: field, no inline change): four each in 2/4, 3/4 and 4/4
(or C), five in 6/8, two in 9/8, three in 2/2 (or C|) and one in 6/4, drawn once at random (seed
2026122302)."""


def verdict_pieces() -> list[Piece]:
    """The verdict split, made (2026-12-23) after the judge split had been scored for three candidates and
    before the network was trained on scores at their marked tempi, to judge that training. The training
    lost on the other splits, so the verdict split was scored once, for the shipped tracker (bench/RESULTS.md,
    "Rhythm, fifth run"); the next decision it is to judge needs a new split."""
    return _scores_and_tunes(VERDICT_SCORES, VERDICT_TUNES)


PROOF_SCORES = (
    "beethoven/opus59no1/movement2.mxl",
    "beethoven/opus59no1/movement3.mxl",
    "beethoven/opus59no2/movement4.mxl",
    "beethoven/opus59no3/movement3.mxl",
    "haydn/opus1no1/movement3.mxl",
    "haydn/opus74no1/movement2.mxl",
    "mozart/k156/movement1.mxl",
    "mozart/k156/movement4.mxl",
    "schumann_clara/polonaise_op1n3.mxl",
    "schumann_clara/polonaise_op1n4.mxl",
)
"""Ten works with their own parts drawn once at random (seed 2026122303) from the 22 of the training's
classical pool that are no other encoding of an evaluation work (`bench/rhythm_train.py`)."""
PROOF_TUNES = (
    "oneills1850/0732-0758_mh.abc#741",
    "essenFolksong/test1.abc#15",
    "oneills1850/1801-1850.abc#1815",
    "oneills1850/1116-1135_mh.abc#1116",
    "oneills1850/1801-1850.abc#1805",
    "oneills1850/0501-0550.abc#521",
    "oneills1850/1116-1135_mh.abc#1132",
    "oneills1850/1376-1475.abc#1422",
    "oneills1850/1376-1475.abc#1465",
    "oneills1850/1801-1850.abc#1828",
    "essenFolksong/test1.abc#10",
    "oneills1850/0487-0500.abc#495",
    "oneills1850/1031-1115.abc#1099",
    "oneills1850/0501-0550.abc#506",
    "oneills1850/1031-1115.abc#1078",
    "essenFolksong/teste.abc#6",
    "oneills1850/1376-1475.abc#1431",
    "oneills1850/0487-0500.abc#498",
    "oneills1850/0501-0550.abc#538",
    "oneills1850/0501-0550.abc#549",
)
"""Tunes of O'Neill's book and the Essen collection from files that no other split draws on, each with one
time signature: four each in 2/4, 3/4, 4/4 and 6/8, two each in 9/8 and 2/2, drawn once at random (seed
2026122303)."""


def proof_pieces() -> list[Piece]:
    """The proof split, made (2026-12-23) after the verdict split had been scored once and before the
    level rule was fitted on the other splits, to judge that rule."""
    return _scores_and_tunes(PROOF_SCORES, PROOF_TUNES)


def every_piece() -> list[Piece]:
    """The pieces of every split: what the training pools must leave out."""
    return pieces() + fresh_pieces() + holdout_pieces() + judge_pieces() + verdict_pieces() + proof_pieces()


def _parse(source: str):  # type: ignore[no-untyped-def]
    """A corpus work, or one tune of a tune book ("book/file.abc#number")."""
    import music21 as m21

    path, _, number = source.partition("#")
    return m21.corpus.parse(path, number=int(number)) if number else m21.corpus.parse(path)


def build_one(piece: Piece, index: int, split: str | None = None) -> Track:
    import music21 as m21

    # A score with its own parts is played at its marked tempo, with every beat within BEAT_RANGE_BPM, which
    # the key says so that its renders at a drawn tempo (set version 10) are not taken for it; the band
    # tunes' renders are unchanged.
    marks = ":marked2" if piece.arrange == "score" else ""
    key = hashlib.sha256(f"{SET_VERSION}:{piece}{marks}".encode()).hexdigest()[:12]
    meta_path = CACHE / f"{key}.json"
    if meta_path.exists():
        return Track(**json.loads(meta_path.read_text()))
    rng = random.Random(key)
    score = _parse(piece.source)
    if piece.arrange.startswith("rebar"):
        score = rebar(score, int(piece.arrange.removeprefix("rebar")))
    grid = score_grid(score)
    meter = grid.meter
    reps = 6
    beats_q = grid.looped(grid.beats_q, reps)
    downs_q, counts = grid.looped_bars(reps)
    first_ts = score.recurse().getElementsByClass(m21.meter.TimeSignature).first()
    beat_q = float(first_ts.beatDuration.quarterLength) if first_ts else 1.0
    marked = marked_beat_bpm(score, beat_q) if piece.arrange == "score" else None
    curve = _tempo(piece, beat_q, rng, marked)
    if piece.arrange == "score":
        curve = beats_in_range(curve, beats_q)
    end_q = float(curve_end_q(curve, beats_q, MAX_SECONDS))
    curve = TempoCurve(curve.quarter_bpm, curve.kind, curve.ratio, span_q=max(end_q, 1.0))
    parts = (
        _program_parts(score, rng)
        if piece.arrange == "score"
        else band_arrangement(
            score, rng, drums=piece.arrange == "band+drums" or piece.arrange.startswith("rebar")
        )
    )
    CACHE.mkdir(parents=True, exist_ok=True)
    midi = CACHE / f"{key}.mid"
    wav = CACHE / f"{key}.wav"
    write_midi(parts, curve, midi, rng, end_q, grid)
    render(midi, wav, SOUNDFONTS[index % len(SOUNDFONTS)])
    in_range = [i for i, q in enumerate(downs_q) if q < end_q]
    beats = curve.seconds(np.array([q for q in beats_q if q < end_q]))
    downs = curve.seconds(np.array([downs_q[i] for i in in_range]))
    ibi = np.diff(beats)
    track = Track(
        name=piece.name,
        split=split or ("dev" if index % 3 == 0 else "test"),
        audio=str(wav),
        beats_s=[round(float(b), 5) for b in beats],
        downbeats_s=[round(float(d), 5) for d in downs],
        beats_per_bar=[counts[i] for i in in_range],
        meter=meter,
        tempo_bpm=round(60.0 / float(np.median(ibi)), 3) if len(ibi) else 0.0,
        tempo_kind=curve.kind,
        tempo_source="marked" if marked is not None else "drawn",
    )
    meta_path.write_text(json.dumps(asdict(track)))
    return track


def beats_in_range(curve: TempoCurve, beats_q: list[float]) -> TempoCurve:
    """The curve with its tempo moved, if it must be and can be, so that the shortest and the longest beat
    of the excerpt's first MAX_SECONDS both play within BEAT_RANGE_BPM."""
    end_q = curve_end_q(curve, beats_q, MAX_SECONDS)
    gaps_q = np.diff([q for q in beats_q if q <= end_q])
    if len(gaps_q) == 0:
        return curve
    lo, hi = BEAT_RANGE_BPM[0] * float(gaps_q.max()), BEAT_RANGE_BPM[1] * float(gaps_q.min())
    if lo > hi:
        return curve
    return TempoCurve(float(np.clip(curve.quarter_bpm, lo, hi)), curve.kind, curve.ratio, curve.span_q)


def curve_end_q(curve: TempoCurve, beats_q: list[float], max_s: float) -> float:
    """The score position where the rendered excerpt stops: at most max_s seconds in, on a beat."""
    probe = TempoCurve(
        curve.quarter_bpm, curve.kind, curve.ratio, span_q=max(beats_q[-1] if beats_q else 1.0, 1.0)
    )
    q = np.array(beats_q or [0.0])
    t = probe.seconds(q)
    inside = q[t <= max_s]
    return float(inside[-1]) if len(inside) else float(q[-1])


def build(limit: int | None = None) -> list[Track]:
    """Every track of the set (rendered on first use, then read from the cache)."""
    chosen = pieces()[:limit] if limit else pieces()
    tracks = [build_one(p, i) for i, p in enumerate(chosen)]
    if limit is None:
        tracks += [build_one(p, 1000 + i, "fresh") for i, p in enumerate(fresh_pieces())]
        tracks += [build_one(p, 2000 + i, "holdout") for i, p in enumerate(holdout_pieces())]
        tracks += [build_one(p, 3000 + i, "judge") for i, p in enumerate(judge_pieces())]
        tracks += [build_one(p, 4000 + i, "verdict") for i, p in enumerate(verdict_pieces())]
        tracks += [build_one(p, 5000 + i, "proof") for i, p in enumerate(proof_pieces())]
    return tracks


if __name__ == "__main__":
    for t in build():
        print(
            t.split,
            t.meter,
            t.main_beats_per_bar,
            f"{t.tempo_bpm:6.1f}",
            t.tempo_kind,
            len(t.beats_s),
            t.name,
        )
