"""Training data and training of the default tracker's beat/downbeat network (wow_audio/rhythm/model.npz).

`python -m bench.rhythm_train --pieces 1100 --build-only` (in the project's env) renders N excerpts
(music21's corpus: Ryan's Mammoth Collection fiddle tunes and Bach chorales, public-domain music, never a
piece of the evaluation set in bench/rhythm_set.py), arranged in varied band styles (drum, bass and chord
patterns per meter, or none), at random tempi and tempo curves, with two General MIDI soundfonts, and trains
a small temporal convolutional network on the tracker's own log-semitone spectrogram to predict beats and
downbeats; `--train-only --epochs 40`, run where torch is (docs/rhythm.md), trains on what was built. The
weights are saved as plain numpy arrays; the service runs them with numpy (no torch). The shipped
ensemble: model.npz, 1,100 excerpts, 40 epochs; model_game.npz, those 1,100 (set version 10's walker)
and `--game 300` (296 excerpts of the game split's tracks, bench/rhythm_game.py), 40 epochs, seed 0.
`--mma N` adds N excerpts of MMA's stdlib grooves (the mma split's source; tried 2026-12-25 and not
shipped: docs/rhythm.md). Reproducible: every random choice is seeded.
"""

from __future__ import annotations

import argparse
import functools
import hashlib
import json
import random
import re
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from bench.rhythm_mma import Style
from bench.rhythm_set import (
    CACHE,
    SOUNDFONTS,
    TempoCurve,
    TempoMark,
    band_bars,
    curve_end_q,
    every_piece,
    mark_in_force,
    rebar,
    render,
    score_grid,
    tempo_marks,
    write_midi,
)

TRAIN_CACHE = CACHE.parent / "rhythm-train"
MODEL_PATH = Path(__file__).resolve().parent.parent / "services/audio/src/wow_audio/rhythm/model.npz"
MAX_SECONDS = 30.0


# ---- varied arrangements -----------------------------------------------------------------------------
CHORD_STYLES = ("oompah", "every", "offbeat", "pad", "arpeggio", "none")
SONG_CHORD_STYLES = ("arpeggio", "arpeggio", "offbeat", "every")
"""A slow tune over an accompaniment that runs at the beat's subdivision, as songs with piano are: there the
fastest regular pulse is the accompaniment's, not the beat, which the fiddle tunes never teach."""


def styled_arrangement(score, rng: random.Random, chord_styles: tuple[str, ...] = CHORD_STYLES):  # type: ignore[no-untyped-def]
    """The tune with a band in one of several styles: which beats the bass, chords and drums mark varies."""
    import music21 as m21

    melody = score.parts[0] if score.parts else score
    drums = rng.choice(["none", "none", "basic", "rock", "offbeat", "march"])
    bass_style = rng.choice(["one", "one-mid", "every", "none"])
    chord_style = rng.choice(list(chord_styles))
    bass, chords, kit = m21.stream.Part(), m21.stream.Part(), m21.stream.Part()
    for bar in band_bars(score):
        root = bar.pitches[0] % 12
        triad = sorted({60 + (p % 12) for p in bar.pitches[:3]})
        beat_q = bar.beat_q
        n_beats = bar.count
        sub = 3 if abs(beat_q - 1.5) < 1e-6 else 2
        tick = beat_q / sub
        for k, at in bar.slots:
            if (
                bass_style == "every"
                or (k == 0 and bass_style != "none")
                or (bass_style == "one-mid" and k == n_beats // 2 and n_beats > 2)
            ):
                _note(
                    bass,
                    at,
                    36 + root + (7 if k and bass_style == "every" and k % 2 else 0),
                    beat_q * 0.8,
                    96,
                )
            if (chord_style == "oompah" and k > 0) or chord_style == "every":
                _chord(chords, at, triad, beat_q * 0.55, 58)
            elif chord_style == "offbeat":
                _chord(chords, at + tick * (sub - 1), triad, tick * 0.8, 60)
            elif chord_style == "pad" and k == 0:
                _chord(chords, at, triad, bar.length_q * 0.95, 45)
            elif chord_style == "arpeggio":
                for j in range(sub):
                    _note(chords, at + j * tick, triad[(k * sub + j) % len(triad)], tick * 0.9, 50)
            _drums(kit, drums, k, n_beats, at, sub, tick)
    parts = [("melody", melody, rng.choice([73, 40, 22, 0, 71, 56, 65, 80, 24, 11]))]
    if bass_style != "none":
        parts.append(("bass", bass, rng.choice([32, 33, 34, 35, 38, 43])))
    if chord_style != "none":
        parts.append(("chords", chords, rng.choice([0, 4, 5, 16, 24, 48, 88, 46])))
    if drums != "none":
        parts.append(("drums", kit, -1))
    return parts


def _note(part, at: float, pitch: int, length: float, velocity: int) -> None:  # type: ignore[no-untyped-def]
    import music21 as m21

    n = m21.note.Note(pitch, quarterLength=max(length, 0.05))
    n.volume.velocity = velocity
    part.insert(at, n)


def _chord(part, at: float, pitches: list[int], length: float, velocity: int) -> None:  # type: ignore[no-untyped-def]
    import music21 as m21

    c = m21.chord.Chord(pitches, quarterLength=max(length, 0.05))
    c.volume.velocity = velocity
    part.insert(at, c)


def _drums(kit, style: str, k: int, n_beats: int, at: float, sub: int, tick: float) -> None:  # type: ignore[no-untyped-def]
    if style == "none":
        return
    if style == "basic":
        _note(kit, at, 36 if k == 0 else (38 if k % 2 else 42), 0.2, 110 if k == 0 else 80)
    elif style == "rock":
        _note(kit, at, 36 if k % 2 == 0 else 38, 0.2, 105)
        for j in range(sub):
            _note(kit, at + j * tick, 42, 0.1, 70 if j else 85)
    elif style == "offbeat":
        if k == 0:
            _note(kit, at, 36, 0.2, 110)
        _note(kit, at + tick * (sub - 1), 46, 0.1, 75)
    elif style == "march":
        if k == 0:
            _note(kit, at, 36, 0.2, 110)
        for j in range(sub):
            _note(kit, at + j * tick, 38, 0.1, 90 if j == 0 else 55)


# ---- one training excerpt -----------------------------------------------------------------------------
def _pool() -> list[str]:
    from music21 import corpus

    held = {_work(p.source) for p in every_piece()}
    root = Path(corpus.__file__).parent
    tunes = sorted(f"ryansMammoth/{p.name}" for p in (root / "ryansMammoth").glob("*.abc"))
    chorales = sorted(f"bach/{p.name}" for p in (root / "bach").glob("bwv*.mxl"))
    return [s for s in tunes + chorales if _work(s) not in held]


@functools.lru_cache(maxsize=4)
def _parsed(source: str):  # type: ignore[no-untyped-def]
    """A corpus work, parsed once per worker for the excerpts drawn from it (a quartet's MusicXML takes
    seconds to parse). Nothing downstream changes the score: re-barring builds a new one."""
    import music21 as m21

    return m21.corpus.parse(source)


@functools.lru_cache(maxsize=4)
def _marks(source: str, beat_q: float) -> tuple[TempoMark, ...]:
    """The work's tempo marks, read once per worker (`tempo_marks` walks the whole score)."""
    return tuple(tempo_marks(_parsed(source), beat_q))


def _build_classical_one(source: str, index: int) -> str | None:
    return build_example(source, index, random_start=True)


def build_song(source: str, index: int) -> str | None:
    """One excerpt of a chorale's melody over a running accompaniment (SONG_CHORD_STYLES)."""
    return build_example(source, index, song=True)


def build_example(source: str, index: int, song: bool = False, random_start: bool = False) -> str | None:
    """Render one excerpt and store its spectrogram and targets; returns the npz path (None if unusable).
    With random_start, the excerpt starts at a bar drawn from the work's first 70 %: a long work gives many
    excerpts, not its first half-minute again and again."""
    import music21 as m21
    from wow_audio.rhythm.features import FPS, log_bands, resample

    # Excerpts of scores with their own parts are played at their marked tempi since "train4".
    tag = "train4" if random_start else "train3"
    key = hashlib.sha256(f"{tag}:{source}:{index}".encode()).hexdigest()[:12]
    out = TRAIN_CACHE / f"{key}.npz"
    if out.exists():
        return str(out)
    rng = random.Random(key)
    try:
        score = _parsed(source)
        if source.startswith("ryansMammoth") and rng.random() < 0.3:
            score = rebar(score, rng.choice([3, 3, 5, 7]))
        grid = score_grid(score)
    except Exception:
        return None
    period_q = grid.end_q - grid.loop_from_q
    if len(grid.beats_q) < 8 or period_q <= 0:
        return None
    reps = 8
    starts = [d for d in grid.downs_q if d < 0.7 * grid.end_q] if random_start else []
    start_q = rng.choice(starts) if starts else 0.0
    beats_q = [b - start_q for b in grid.looped(grid.beats_q, reps) if b >= start_q]
    downs_q = [d - start_q for d in grid.looped_bars(reps)[0] if d >= start_q]
    first = score.recurse().getElementsByClass(m21.meter.TimeSignature).first()
    beat_q = float(first.beatDuration.quarterLength) if first else 1.0
    marked = mark_in_force(_marks(source, beat_q), start_q) if random_start else None
    if marked is not None:
        bpm = marked * rng.uniform(0.9, 1.1)
    else:
        bpm = rng.uniform(45, 135) if beat_q > 1.2 else rng.uniform(55, 215)
    kind = rng.choices(["steady", "ramp", "step"], [0.6, 0.25, 0.15])[0]
    curve = TempoCurve(bpm * beat_q, kind, rng.uniform(0.82, 1.18) if kind != "steady" else 1.0)
    end_q = curve_end_q(curve, beats_q, MAX_SECONDS)
    curve = TempoCurve(curve.quarter_bpm, curve.kind, curve.ratio, span_q=max(end_q, 1.0))
    parts = (
        styled_arrangement(score, rng, SONG_CHORD_STYLES if song else CHORD_STYLES)
        if song or source.startswith("ryansMammoth")
        else [
            (f"p{i}", p, rng.choice([0, 40, 41, 42, 52, 19, 24, 71, 68])) for i, p in enumerate(score.parts)
        ]
    )
    TRAIN_CACHE.mkdir(parents=True, exist_ok=True)
    midi, wav = TRAIN_CACHE / f"{key}.mid", TRAIN_CACHE / f"{key}.wav"
    write_midi(parts, curve, midi, rng, end_q + start_q, grid, start_q)
    render(midi, wav, SOUNDFONTS[index % len(SOUNDFONTS)])
    import soundfile as sf

    y, sr = sf.read(str(wav), dtype="float32", always_2d=True)
    wav.unlink()
    midi.unlink()
    spec = log_bands(resample(y.mean(axis=1), int(sr)))
    n = spec.shape[1]
    beats = curve.seconds(np.array([q for q in beats_q if q <= end_q]))
    downs = curve.seconds(np.array([q for q in downs_q if q <= end_q]))
    target = np.zeros((2, n), np.float32)
    for row, times in ((0, beats), (1, downs)):
        f = np.round(times * FPS).astype(int)
        f = f[(f >= 0) & (f < n)]
        target[row, f] = 1.0
    np.savez_compressed(out, spec=spec.astype(np.float16), target=target)
    return str(out)


CLASSICAL_DIRS = (
    "beethoven",
    "haydn",
    "mozart",
    "schubert",
    "schumann_robert",
    "schumann_clara",
    "chopin",
    "corelli",
    "handel",
    "joplin",
    "cpebach",
    "beach",
    "weber",
)
"""Composers of the optional classical pool. Monteverdi's madrigals are left out: they were 49 of its 110
works, so nearly half of every classical draw was one style of vocal polyphony. So is Verdi's one work, in
3/8 with one beat to the bar, a meter the tracker does not report."""


def _classical_pool() -> list[str]:
    """Scores with their own parts (quartets, piano, songs, madrigals), none of the evaluation set's."""
    from music21 import corpus

    # Case-blind: the corpus holds Handel's "Lascia ch'io pianga" under two spellings of one name. Blind to
    # the format too: it holds some movements twice, as MusicXML and as Humdrum (opus18no1's four).
    held = {_work(p.source) for p in every_piece()}
    root = Path(corpus.__file__).parent
    found = []
    for d in CLASSICAL_DIRS:
        for f in sorted((root / d).rglob("*")):
            if f.suffix in (".mxl", ".xml", ".krn", ".musicxml"):
                rel = f.relative_to(root).as_posix()
                if _work(rel) not in held:
                    found.append(rel)
    return found


def _work(source: str) -> str:
    """A corpus path as the work it holds: no tune number, no file format, no case."""
    return Path(source.partition("#")[0]).with_suffix("").as_posix().lower()


def build_classical(count: int, workers: int = 2) -> list[str]:
    """Excerpts of the classical pool (several per work, from different starts), each at about the tempo
    the score marks where it starts, or at a random one where it marks none."""
    pool = _classical_pool()
    rng = random.Random(11)
    chosen = [rng.choice(pool) for _ in range(count)]
    # Grouped by work, so that each worker's parse cache serves a run of excerpts of one work.
    order = sorted(range(count), key=lambda i: chosen[i])
    chosen = [chosen[i] for i in order]
    with ProcessPoolExecutor(workers) as ex:
        paths = list(ex.map(_build_classical_one, chosen, range(100_000, 100_000 + count), chunksize=6))
    return [p for p in paths if p]


def build_songs(count: int, workers: int = 2) -> list[str]:
    """Excerpts of Bach chorales' melodies arranged as songs with a running accompaniment."""
    chorales = [s for s in _pool() if s.startswith("bach/")]
    rng = random.Random(13)
    chosen = [rng.choice(chorales) for _ in range(count)]
    with ProcessPoolExecutor(workers) as ex:
        paths = list(ex.map(build_song, chosen, range(200_000, 200_000 + count), chunksize=4))
    return [p for p in paths if p]


GAME_TEMPO_SCALE = (0.85, 1.15)


def build_game_example(split: str, name: str, midi_bytes: bytes, index: int) -> str | None:
    """One excerpt of a game-music track (bench/rhythm_game.py) as sequenced, from a downbeat in its
    first 70 %, its tempo map scaled by a factor drawn from GAME_TEMPO_SCALE; the targets are the file's
    own grid."""
    import io

    import mido

    from bench.rhythm_game import normalise

    key = hashlib.sha256(f"game1:{split}:{name}:{index}".encode()).hexdigest()[:12]
    out = TRAIN_CACHE / f"{key}.npz"
    if out.exists():
        return str(out)
    rng = random.Random(key)
    song = mido.MidiFile(file=io.BytesIO(normalise(midi_bytes)))
    scale = rng.uniform(*GAME_TEMPO_SCALE)
    for msg in song.tracks[0]:
        if msg.type == "set_tempo":
            msg.tempo = max(1, round(msg.tempo / scale))
    return render_excerpt(song, key, index, rng, 0.7)


def render_excerpt(song, key: str, index: int, rng: random.Random, start_share: float) -> str | None:  # type: ignore[no-untyped-def]
    """The training excerpt of a MIDI song (a mido.MidiFile): MAX_SECONDS from a downbeat drawn in its first
    `start_share`, rendered with one of the soundfonts, its targets the file's own beats and downbeats;
    saved as TRAIN_CACHE/key.npz. None where less than 10 s of it sounds."""
    import pretty_midi
    import soundfile as sf
    from wow_audio.rhythm.features import FPS, log_bands, resample

    TRAIN_CACHE.mkdir(parents=True, exist_ok=True)
    midi, wav = TRAIN_CACHE / f"{key}.mid", TRAIN_CACHE / f"{key}.wav"
    song.save(str(midi))
    pm = pretty_midi.PrettyMIDI(str(midi))
    downs = np.asarray(pm.get_downbeats())
    starts = downs[downs < start_share * pm.get_end_time()]
    start_s = float(rng.choice(list(starts))) if len(starts) else 0.0
    render(midi, wav, SOUNDFONTS[index % len(SOUNDFONTS)])
    y, sr = sf.read(str(wav), dtype="float32", always_2d=True)
    wav.unlink()
    midi.unlink()
    y = y[int(start_s * sr) : int((start_s + MAX_SECONDS) * sr)]
    if len(y) < 10 * sr:
        return None
    spec = log_bands(resample(y.mean(axis=1), int(sr)))
    n = spec.shape[1]
    target = np.zeros((2, n), np.float32)
    for row, times in ((0, np.asarray(pm.get_beats())), (1, downs)):
        f = np.round((times - start_s) * FPS).astype(int)
        f = f[(f >= 0) & (f < n)]
        target[row, f] = 1.0
    out = TRAIN_CACHE / f"{key}.npz"
    np.savez_compressed(out, spec=spec.astype(np.float16), target=target)
    return str(out)


def build_game(count: int, workers: int = 2) -> list[str]:
    """Excerpts of the `game` split's tracks, round-robin (never of `game2`, the split that judges them)."""
    from bench.rhythm_game import game_midis

    tracks = [(sp, name, body) for sp, name, body in game_midis() if sp == "game"]
    jobs = [tracks[i % len(tracks)] for i in range(count)] if tracks else []
    with ProcessPoolExecutor(workers) as ex:
        paths = (
            list(
                ex.map(
                    build_game_example, *zip(*jobs, strict=True), range(300_000, 300_000 + count), chunksize=4
                )
            )
            if jobs
            else []
        )
    return [p for p in paths if p]


MMA_BPM = (75.0, 150.0)
"""Where a style states no tempo, its training songs are played at one drawn here [1/min]."""
MMA_TEMPO_SCALE = (0.85, 1.15)
"""Where it states one, at that tempo scaled by a factor drawn here [1]."""
NOT_A_MAIN_GROOVE = re.compile(r"intro|end|fill|break", re.IGNORECASE)


def mma_grooves() -> list[tuple[str, str]]:
    """(style, groove) for every main groove of every usable style of MMA's stdlib (the `mma` split's
    source, bench/rhythm_mma.py): its variations (Sus, Plus, bridge versions), not its intros, endings or
    fills. Never MMA's other libraries, which the mma2 and mma3 splits are drawn from."""
    from bench.rhythm_mma import STDLIB, styles

    out = []
    for style in styles():
        text = (STDLIB / f"{style.name}.mma").read_text(errors="replace")
        grooves = re.findall(r"^\s*DefGroove\s+(\S+)", text, re.MULTILINE | re.IGNORECASE)
        out += [(style.name, g) for g in dict.fromkeys(grooves) if not NOT_A_MAIN_GROOVE.search(g)]
    return out


def mma_training_song(style: Style, groove: str, rng: random.Random) -> str:
    """An MMA song in one groove of `style`: a tempo near the style's own, and a chord progression drawn
    bar by bar, so that a chord change is no sure bar line: a bar takes a new chord (60 %), holds the one
    before (30 %) or, with an even number of beats, changes chord half-way (10 %)."""
    from bench.rhythm_mma import KEYS, stated_bpm

    stated = stated_bpm(style.doc)
    bpm = stated * rng.uniform(*MMA_TEMPO_SCALE) if stated else rng.uniform(*MMA_BPM)
    key = KEYS[rng.choice(sorted(KEYS))]
    chords = list(key.values())
    bars = int((MAX_SECONDS + 10.0) * bpm / 60.0 / style.beats) + 2
    lines = [f"RndSeed {rng.randrange(1, 1 << 30)}", f"Tempo {bpm:.1f}", f"Groove {groove}"]
    chord = key["I"]
    for k in range(bars):
        roll = rng.random()
        if roll < 0.1 and style.beats % 2 == 0:
            half = style.beats // 2
            other = rng.choice(chords)
            lines.append(f"{k + 1} {chord} " + " / " * (half - 1) + other + " /" * (half - 1))
            chord = other
            continue
        if k == 0 or roll > 0.4:
            chord = rng.choice(chords)
        lines.append(f"{k + 1} {chord}")
    return "\n".join(lines) + "\n"


def build_mma_example(style_name: str, groove: str, index: int) -> str | None:
    """One excerpt of an MMA groove (`mma_training_song`), from a downbeat in the first quarter of its song,
    rendered as the game excerpts are; the targets are the MIDI's own grid."""
    import io
    import subprocess

    import mido

    from bench.rhythm_game import normalise
    from bench.rhythm_mma import STDLIB, mma_midi, parse_style

    key = hashlib.sha256(f"mma1:{style_name}:{groove}:{index}".encode()).hexdigest()[:12]
    out = TRAIN_CACHE / f"{key}.npz"
    if out.exists():
        return str(out)
    rng = random.Random(key)
    style = parse_style(style_name, (STDLIB / f"{style_name}.mma").read_text(errors="replace"))
    if style is None:
        return None
    try:
        body = normalise(mma_midi(mma_training_song(style, groove, rng)))
    except (subprocess.CalledProcessError, subprocess.TimeoutExpired):
        return None
    return render_excerpt(mido.MidiFile(file=io.BytesIO(body)), key, index, rng, 0.25)


def build_mma(count: int, workers: int = 2) -> list[str]:
    """Excerpts of MMA's stdlib grooves, round-robin over them in a seeded order."""
    grooves = mma_grooves()
    random.Random(11).shuffle(grooves)
    jobs = [grooves[i % len(grooves)] for i in range(count)] if grooves else []
    if not jobs:
        return []
    names, kinds = zip(*jobs, strict=True)
    with ProcessPoolExecutor(workers) as ex:
        paths = list(ex.map(build_mma_example, names, kinds, range(400_000, 400_000 + count), chunksize=4))
    return [p for p in paths if p]


def build_set(count: int, workers: int = 2) -> list[str]:
    pool = _pool()
    rng = random.Random(7)
    chosen = [rng.choice(pool) for _ in range(count)]
    with ProcessPoolExecutor(workers) as ex:
        paths = list(ex.map(build_example, chosen, range(count), chunksize=4))
    return [p for p in paths if p]


# ---- training (torch, offline) --------------------------------------------------------------------------
def train(paths: list[str], epochs: int, seed: int = 0, crop_s: float = 15.0) -> dict[str, np.ndarray]:
    """The network on the excerpts, each batch item a random crop_s-second window of one excerpt."""
    import importlib.util

    import torch
    from torch import nn

    # The model's shape, read from its module by path: this step runs where torch is, not the service's deps.
    spec = importlib.util.spec_from_file_location("model", MODEL_PATH.with_name("model.py"))
    assert spec is not None
    assert spec.loader is not None
    shape = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(shape)
    CHANNELS, DILATIONS, KERNEL = shape.CHANNELS, shape.DILATIONS, shape.KERNEL  # noqa: N806

    torch.manual_seed(seed)
    torch.set_num_threads(2)
    data = []
    for p in paths:
        z = np.load(p)
        data.append((torch.from_numpy(z["spec"].astype(np.float32)), torch.from_numpy(z["target"])))
    n_in = data[0][0].shape[0]

    class Block(nn.Module):
        def __init__(self, d: int) -> None:
            super().__init__()
            self.conv = nn.Conv1d(CHANNELS, CHANNELS, KERNEL, dilation=d, padding=d * (KERNEL - 1) // 2)
            self.drop = nn.Dropout(0.1)

        def forward(self, x: torch.Tensor) -> torch.Tensor:
            return x + self.drop(nn.functional.elu(self.conv(x)))

    class Net(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.inp = nn.Conv1d(n_in, CHANNELS, 3, padding=1)
            self.blocks = nn.ModuleList([Block(d) for d in DILATIONS])
            self.out = nn.Conv1d(CHANNELS, 2, 1)

        def forward(self, x: torch.Tensor) -> torch.Tensor:
            h = nn.functional.elu(self.inp(x))
            for b in self.blocks:
                h = b(h)
            return self.out(h)

    net = Net()
    opt = torch.optim.Adam(net.parameters(), lr=2e-3)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, epochs)
    crop = int(crop_s * 100)  # frames at the features' 100 fps
    widen = torch.tensor([[[0.5, 1.0, 0.5]]])
    for epoch in range(epochs):
        order = torch.randperm(len(data))
        total = 0.0
        for start in range(0, len(order), 8):
            xs, ys = [], []
            for i in order[start : start + 8].tolist():
                spec, tgt = data[i]
                if spec.shape[1] < crop:
                    continue
                s = int(torch.randint(0, spec.shape[1] - crop + 1, (1,)))
                gain = float(torch.empty(1).uniform_(-0.3, 0.3))
                xs.append(spec[:, s : s + crop] + gain)
                ys.append(tgt[:, s : s + crop])
            if not xs:
                continue
            x, y = torch.stack(xs), torch.stack(ys)
            # Targets widened to the neighbouring frames (at half weight), as beat networks are trained.
            soft = torch.clamp(nn.functional.conv1d(y.reshape(-1, 1, crop), widen, padding=1), 0, 1).reshape(
                y.shape
            )
            logits = net(x)
            weight = 1.0 + 8.0 * soft
            loss = nn.functional.binary_cross_entropy_with_logits(logits, soft, weight=weight)
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(xs)
        sched.step()
        print(f"epoch {epoch + 1}/{epochs}: loss {total / len(data):.4f}", flush=True)
    net.eval()
    weights = {k: v.detach().numpy().astype(np.float32) for k, v in net.state_dict().items()}
    return weights


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pieces", type=int, default=600)
    ap.add_argument("--epochs", type=int, default=40)
    ap.add_argument("--build-only", action="store_true")
    ap.add_argument("--train-only", action="store_true", help="train on the excerpts already built")
    ap.add_argument("--out", type=Path, default=MODEL_PATH)
    ap.add_argument("--cache", type=Path, default=TRAIN_CACHE, help="with --train-only: excerpts from here")
    # Measured 2026-12-23 with the scores played at their marked tempi (bench/runs/rhythm-train-experiments-
    # 2026-12-23b.log): 300 classical excerpts at the tempo marked where each starts, on top of the 1,100,
    # lifted the scores of dev / test / fresh (tempo within 4 % 0.50 -> 0.56, meter 0.56 -> 0.67) and set
    # back their tunes (tempo 0.90 -> 0.89, meter 0.96 -> 0.92) and holdout's scores (beat F 0.62 -> 0.53).
    # Not shipped.
    # Measured 2026-12-18 on set version 9 (dev / test / fresh, default backend): 300 classical excerpts
    # (random starts, no madrigals) and 300 songs on top of the 1,100 left the scores with their own parts
    # where they were (tempo within 4 % 0.6 on dev and test) and made fresh worse (beat F 0.965 -> 0.935,
    # tempo 0.909 -> 0.864); dev and test moved by a track or less. Not shipped.
    # Measured earlier: 300 classical excerpts (madrigals among them) on top of the 1,100 made dev worse
    # (beat F 0.87 -> 0.78), so the shipped weights are trained without them; the option stays for the next
    # data experiment.
    ap.add_argument("--classical", type=int, default=0, help="excerpts of classical scores to add")
    # Measured 2026-12-18: 400 song excerpts on top of the 1,100 made test worse (tempo within 4 % 0.906 ->
    # 0.844, beat F 0.906 -> 0.891; dev beat F 0.838 -> 0.833): the shipped weights are trained without them.
    ap.add_argument("--songs", type=int, default=0, help="excerpts of chorale melodies as songs to add")
    # Measured 2026-12-18 (dev / test, default backend): 30 s windows, so the network's long receptive field
    # sees whole phrases in training, made both worse (beat F 0.838 -> 0.821 / 0.906 -> 0.888, tempo within
    # 4 % on test 0.906 -> 0.844). A second seed alone gave 0.833 / 0.889, and the average of the two
    # networks' activations 0.832 / 0.909 with dev's meter 0.875 -> 0.812: seed-to-seed spread is as large as
    # these changes, and neither is shipped.
    ap.add_argument("--game", type=int, default=0, help="excerpts of the game split's tracks to add")
    ap.add_argument("--mma", type=int, default=0, help="excerpts of MMA's stdlib grooves to add")
    ap.add_argument("--crop-s", type=float, default=15.0, help="training window [s]")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    if a.train_only:
        paths = sorted(str(p) for p in a.cache.glob("*.npz"))
    else:
        paths = build_set(a.pieces) + build_classical(a.classical) + build_songs(a.songs)
        paths += build_game(a.game) + build_mma(a.mma)
    print(f"{len(paths)} training excerpts in {TRAIN_CACHE}", flush=True)
    if a.build_only:
        return
    weights = train(paths, a.epochs, a.seed, a.crop_s)
    meta = {
        "pieces": len(paths),
        "epochs": a.epochs,
        "crop_s": a.crop_s,
        "seed": a.seed,
        "source": f"the excerpts built in {a.cache}"
        if a.train_only
        else "music21 corpus: ryansMammoth, bach chorales, classical scores outside the evaluation set"
        + (f"; {a.game} excerpts of Freedoom's soundtrack, the game split" if a.game else "")
        + (f"; {a.mma} excerpts of MMA's stdlib grooves" if a.mma else ""),
    }
    np.savez(a.out, meta=np.array(json.dumps(meta)), **weights)
    print(f"saved {a.out} ({a.out.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
