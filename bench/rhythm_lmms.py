"""Produced electronic music: the demo projects Debian's LMMS ships, rendered by LMMS itself.

Every other split is MIDI played through a General MIDI soundfont. This one is not: each track is a
finished LMMS project (drum machines and samples, synth bass, pads, leads, effects), as its producer
arranged it, rendered by the program it was made in. It is the third kind of music in the evaluation, and
no network of ours has been trained on it.

Source: Debian's `lmms-common` (the projects, in `/usr/share/lmms/projects/{demos,shorties}`) and `lmms`
(the renderer, `lmms render`; Debian: `apt-get install lmms`). The projects are read where they are
installed, or from `lmms-common` fetched with `apt-get download` into the cache; the renderer must be
installed. Nothing of either is kept in the repo. The rules this split was built and is used by were
written before it was scored: `bench/runs/rhythm-lmms-protocol-2026-12-24.txt`.

Truth is the project's own grid. LMMS counts its tempo in quarter notes: a beat on each quarter (each
dotted quarter in a compound meter), from the start of the song, a downbeat at each bar. A project whose
tempo is automated is left out. A bar of 8 quarters or of one whole note is counted as bars of 4/4 from
the same start, and marked `meter_stated=False`. The truth runs from the last downbeat at or before the
first sound to the last sound, within the first MAX_SECONDS.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import zlib
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from bench.debs import unpacked
from bench.rhythm_game import bar_lengths, beats_in_bar
from bench.rhythm_set import MAX_SECONDS, CacheEntry, Track

PACKAGE = "lmms-common"
INSTALLED = Path("/usr/share/lmms/projects")
FOLDERS = ("demos", "shorties")
SPLIT = "lmms"
LMMS_VERSION = 1
"""Bump when the builder changes, so cached renders are redone."""
MIN_SOUND_S = 20.0
"""A project with less sound than this within MAX_SECONDS is left out (mir_eval trims the first 5 s)."""
SILENCE_DB = 40.0
"""A frame this far under the render's loudest is silence [dB]."""
FRAME_S = 0.02


@dataclass(frozen=True)
class Head:
    """What a project says of its grid."""

    bpm: float
    """Quarter notes per minute [1/min]."""
    numerator: int
    denominator: int
    tempo_automated: bool


def project_xml(raw: bytes) -> bytes:
    """The XML of an `.mmp` (plain) or `.mmpz` (Qt's qCompress: a 4-byte big-endian length, then zlib)."""
    if raw.lstrip()[:1] == b"<":
        return raw
    return zlib.decompress(raw[4:])


def read_head(xml: bytes) -> Head:
    """The tempo and time signature in `<head>`. A tempo under automation appears as a `<bpm id=…>` child
    whose id an automation pattern's `<object id=…>` names."""
    root = ElementTree.fromstring(xml)  # noqa: S314 - a Debian package's own files, not a user's upload
    head = root.find("head")
    if head is None:
        raise ValueError("not an LMMS project: no <head>")
    bpm_el = head.find("bpm")
    bpm = head.get("bpm") or (bpm_el.get("value") if bpm_el is not None else None)
    if bpm is None:
        raise ValueError("the project states no tempo")
    automated_ids = {o.get("id") for o in root.iter("object")}
    bpm_id = bpm_el.get("id") if bpm_el is not None else None
    return Head(
        bpm=float(bpm),
        numerator=int(head.get("timesig_numerator", "4")),
        denominator=int(head.get("timesig_denominator", "4")),
        tempo_automated=bpm_id is not None and bpm_id in automated_ids,
    )


def grid(head: Head, end_s: float) -> tuple[np.ndarray, np.ndarray, int, bool]:
    """(beats [s], downbeats [s], beats per bar, meter stated) of the project's grid up to end_s."""
    quarters_per_bar = 4.0 * head.numerator / head.denominator
    stated = head.numerator > 1 and quarters_per_bar != 8.0
    numerator, denominator = (head.numerator, head.denominator) if stated else (4, 4)
    per_bar = beats_in_bar(numerator, denominator)
    bar_s = 4.0 * numerator / denominator * 60.0 / head.bpm
    beat_s = bar_s / per_bar
    beats = np.arange(0.0, end_s + 1e-9, beat_s)
    downs = beats[::per_bar]
    return beats, downs, per_bar, stated


def sound_span(audio: np.ndarray, sr: int) -> tuple[float, float] | None:
    """(first, last) time with sound [s]: frames within SILENCE_DB of the loudest. None if all silent."""
    hop = max(1, int(FRAME_S * sr))
    frames = len(audio) // hop
    if frames == 0:
        return None
    power = np.mean(audio[: frames * hop].reshape(frames, hop) ** 2, axis=1)
    peak = float(power.max())
    if peak <= 0.0:
        return None
    loud = np.flatnonzero(power >= peak * 10.0 ** (-SILENCE_DB / 10.0))
    return float(loud[0] * hop / sr), float((loud[-1] + 1) * hop / sr)


def projects_root() -> Path:
    """The projects directory: the installed package's, else one unpacked into the cache."""
    if all((INSTALLED / f).is_dir() for f in FOLDERS):
        return INSTALLED
    return unpacked(PACKAGE) / "usr" / "share" / "lmms" / "projects"


def projects() -> list[Path]:
    root = projects_root()
    return sorted(p for f in FOLDERS for p in (root / f).rglob("*.mmp*") if p.suffix in (".mmp", ".mmpz"))


RENDER_ATTEMPTS = 3
"""Renders of one project before its crash is the builder's error."""


def render(project: Path, wav: Path) -> None:
    """LMMS's own render of the whole song, with no screen (Qt's offscreen platform)."""
    lmms = shutil.which("lmms")
    if lmms is None:
        raise RuntimeError("the lmms split needs LMMS to render it (Debian: apt-get install lmms)")
    root = ["--allowroot"] if os.geteuid() == 0 else []  # it refuses root unless told
    command = [lmms, *root, "render", str(project), "--format", "wav", "--output", str(wav)]
    for attempt in range(RENDER_ATTEMPTS):
        done = subprocess.run(
            command,
            check=False,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env={**os.environ, "QT_QPA_PLATFORM": "offscreen"},
            timeout=900,
        )
        # A crash (a signal) is retried: LMMS 1.2 sometimes dies rendering a project it renders the next time.
        if done.returncode >= 0 or attempt == RENDER_ATTEMPTS - 1:
            done.check_returncode()
            return


def build_one(project: Path) -> Track | None:
    """The track of one project (rendered on first use, then read from the cache); None if left out."""
    import soundfile as sf

    raw = project.read_bytes()
    entry = CacheEntry.of(f"lmms{LMMS_VERSION}:{project.name}:", raw)
    built, cached = entry.load()
    if built:
        return cached
    head = read_head(project_xml(raw))
    if head.tempo_automated:
        return entry.store(None)
    with tempfile.TemporaryDirectory() as tmp:
        full = Path(tmp) / "full.wav"
        render(project, full)
        audio, sr = sf.read(full, dtype="float32", always_2d=True)
    audio = audio[: int(MAX_SECONDS * sr)]
    track = track_of(project.stem, head, audio, int(sr), entry.path("wav"))
    if track is not None:
        sf.write(track.audio, audio, sr)
    return entry.store(track)


def track_of(name: str, head: Head, audio: np.ndarray, sr: int, wav: Path) -> Track | None:
    """The truth of one render (its first MAX_SECONDS), or None when it holds too little sound."""
    span = sound_span(audio.mean(axis=1) if audio.ndim == 2 else audio, sr)
    if span is None or span[1] - span[0] < MIN_SOUND_S:
        return None
    beats, downs, per_bar, stated = grid(head, span[1])
    start = float(downs[downs <= span[0] + 1e-6][-1])
    beats, downs = beats[beats >= start - 1e-6], downs[downs >= start - 1e-6]
    return Track(
        name=f"lmms-{name}",
        split=SPLIT,
        audio=str(wav),
        beats_s=[round(float(b), 5) for b in beats],
        downbeats_s=[round(float(d), 5) for d in downs],
        beats_per_bar=bar_lengths(beats, downs, per_bar),
        meter=f"{head.numerator}/{head.denominator}",
        tempo_bpm=round(60.0 / float(np.median(np.diff(beats))), 3),
        tempo_kind="steady",
        tempo_source="project",
        meter_stated=stated,
    )


def build() -> list[Track]:
    return [t for p in projects() if (t := build_one(p)) is not None]


if __name__ == "__main__":
    for t in build():
        stated = "stated" if t.meter_stated else "unstated"
        print(t.split, t.meter, stated, t.main_beats_per_bar, f"{t.tempo_bpm:6.1f}", t.name)
