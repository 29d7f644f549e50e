"""Small band arrangements as MIDI (pretty_midi) and their renders through FluidSynth with a General MIDI
soundfont from Debian's packages: multi-instrument music whose true beat grid is known by construction."""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pretty_midi

SOUNDFONTS = ("/usr/share/sounds/sf2/TimGM6mb.sf2", "/usr/share/sounds/sf2/FluidR3_GM.sf2")


@dataclass(frozen=True)
class Piece:
    midi: Path
    beats_s: np.ndarray
    downbeats_s: np.ndarray
    beats_per_bar: int


def band(
    path: Path,
    *,
    bpm: float,
    beats_per_bar: int,
    bars: int,
    first_s: float = 0.4,
    seed: int = 0,
    tatums: int = 2,
) -> Piece:
    """Bass on each bar, chords on the other beats, a melody in eighths, kick/snare/hat: a dance band.
    With tatums=3 the melody plays three notes a beat, as a jig's does (6/8 at two beats a bar)."""
    rng = np.random.default_rng(seed)
    beat = 60.0 / bpm
    pm = pretty_midi.PrettyMIDI(initial_tempo=bpm)
    bass = pretty_midi.Instrument(33)
    keys = pretty_midi.Instrument(0)
    lead = pretty_midi.Instrument(73)
    kit = pretty_midi.Instrument(0, is_drum=True)
    roots = [0, 5, 7, 0, 9, 5, 7, 0]
    beats, downs = [], []
    for b in range(bars):
        t0 = first_s + b * beats_per_bar * beat
        root = 36 + roots[b % len(roots)]
        downs.append(t0)
        bass.notes.append(pretty_midi.Note(105, root, t0, t0 + beat * 0.9))
        for k in range(beats_per_bar):
            t = t0 + k * beat
            beats.append(t)
            if k:
                for p in (root + 24, root + 28, root + 31):
                    keys.notes.append(pretty_midi.Note(60, p, t, t + beat * 0.5))
            drum = 36 if k == 0 else (38 if k % 2 else 42)
            kit.notes.append(pretty_midi.Note(110 if k == 0 else 75, drum, t, t + 0.1))
            for j in range(tatums):
                p = int(72 + rng.choice([0, 2, 4, 7, 9]) + roots[b % len(roots)] % 12)
                on, off = t + j / tatums * beat, t + (j + 0.9) / tatums * beat
                lead.notes.append(pretty_midi.Note(70, p, on, off))
    pm.instruments.extend([bass, keys, lead, kit])
    pm.write(str(path))
    return Piece(path, np.array(beats), np.array(downs), beats_per_bar)


def render(midi: Path, wav: Path, sr: int = 44_100) -> Path:
    fluidsynth = shutil.which("fluidsynth")
    soundfont = next((s for s in SOUNDFONTS if Path(s).exists()), None)
    if fluidsynth is None or soundfont is None:
        raise RuntimeError(
            "fluidsynth and a GM soundfont are needed (deploy/scripts/system-deps.sh installs them)"
        )
    subprocess.run(
        [fluidsynth, "-ni", "-q", "-g", "0.6", "-r", str(sr), "-F", str(wav), soundfont, str(midi)],
        check=True,
        capture_output=True,
    )
    return wav
