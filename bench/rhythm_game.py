"""Game music as its composers sequenced it: Freedoom's MIDI soundtrack, rendered with FluidSynth.

The rest of the evaluation set (bench/rhythm_set.py) is scores and tunes that the set's own code arranges
and times. This material is not: each track is a finished multi-track General MIDI composition (drum kit,
bass, pads, leads), played at its own tempo map (some ramp or step), in its own meters (3/4, 6/8, 7/4,
changes mid-piece). It is the kind of music the independent evaluation holds, from a source the
independent evaluation does not use.

Source: Debian's `freedoom` package (Freedoom 0.12, three-clause BSD licence: `/usr/share/doc/freedoom/
copyright`), whose two WADs hold the soundtrack as MIDI lumps (`D_*`). The package is read where it is
installed, or fetched with `apt-get download` and unpacked into the cache (no root needed, no game engine
installed); nothing of it is kept in the repo.

Truth is the MIDI file's own grid, as pretty_midi reads it: a beat on each beat of the time signature in
force (dotted quarters in compound meters), a downbeat at each bar. A file without a time signature is 4/4
by the MIDI standard; its tracks are marked `meter_stated=False`, since their bars may be the sequencer's
default rather than the composer's. Each track is the piece's first MAX_SECONDS.

Splits: `game` (Freedoom: Phase 1) and `game2` (Phase 2), made before either was scored. A lump both
phases hold is kept once, in the first.
"""

from __future__ import annotations

import hashlib
import itertools
import struct
import tempfile
from pathlib import Path

import numpy as np

from bench.debs import unpacked
from bench.rhythm_set import BEAT_RANGE_BPM, MAX_SECONDS, SOUNDFONTS, CacheEntry, Track, render

PACKAGE = "freedoom"
INSTALLED = Path("/usr/share/games/doom")
WADS = {"game": "freedoom1.wad", "game2": "freedoom2.wad"}
GAME_SPLITS = tuple(WADS)
GAME_VERSION = 1
"""Bump when the builder changes, so cached renders are redone."""
MIN_SECONDS = 20.0
"""A lump shorter than this (a jingle) is left out: mir_eval trims the first 5 s. So is one whose beats,
as pretty_midi counts them, leave BEAT_RANGE_BPM (a 6/4 at 85 quarters a minute counts dotted halves at 28),
as the set's scores are kept within it."""


def wad_root() -> Path:
    """The directory holding the package's WADs: the installed package, else one unpacked into the cache."""
    if all((INSTALLED / w).exists() for w in WADS.values()):
        return INSTALLED
    return unpacked(PACKAGE) / "usr" / "share" / "games" / "doom"


def music_lumps(wad: bytes) -> list[tuple[str, bytes]]:
    """(lump name, bytes) of every MIDI music lump (`D_*`, starting with `MThd`) in a WAD, in directory
    order. A WAD is a 12-byte header (magic, lump count, directory offset) and a directory of 16-byte
    entries (offset, size, 8-byte name)."""
    magic, count, directory = struct.unpack_from("<4sii", wad, 0)
    if magic not in (b"IWAD", b"PWAD"):
        raise ValueError(f"not a WAD (magic {magic!r})")
    out = []
    for i in range(count):
        offset, size, raw = struct.unpack_from("<ii8s", wad, directory + 16 * i)
        name = raw.rstrip(b"\0").decode("ascii", "replace")
        body = wad[offset : offset + size]
        if name.startswith("D_") and body[:4] == b"MThd":
            out.append((name, body))
    return out


def game_midis() -> list[tuple[str, str, bytes]]:
    """(split, track name, MIDI bytes) of the soundtrack, each distinct file once."""
    root = wad_root()
    seen: set[str] = set()
    out = []
    for split, wad in WADS.items():
        for lump, body in music_lumps((root / wad).read_bytes()):
            digest = hashlib.sha256(body).hexdigest()
            if digest in seen:
                continue
            seen.add(digest)
            out.append((split, f"freedoom-{wad.removesuffix('.wad')[-1]}-{lump.lower()}", body))
    return out


META_TO_FIRST = ("set_tempo", "time_signature", "key_signature")


def normalise(midi_bytes: bytes) -> bytes:
    """The file with every tempo, time- and key-signature event moved to the first track, where the
    standard puts them (type 1). Several of the soundtrack's files set their tempo on a later track:
    FluidSynth plays that tempo, pretty_midi reads only the first track's and would time the truth at
    120 BPM. Rendered and read from one normalised file, the two cannot disagree."""
    import io

    import mido

    song = mido.MidiFile(file=io.BytesIO(midi_bytes))
    if song.type != 1 or len(song.tracks) < 2:
        return midi_bytes
    meta: list[tuple[int, int, mido.MetaMessage]] = []
    for index, track in enumerate(song.tracks):
        tick, kept = 0, []
        for msg in track:
            tick += msg.time
            if index > 0 and msg.type in META_TO_FIRST:
                meta.append((tick, index, msg))
            else:
                kept.append((tick, msg))
        if index == 0:
            meta += [(t, 0, m) for t, m in kept]
        else:
            song.tracks[index] = _relative(kept)
    meta.sort(key=lambda e: (e[0], e[1]))
    song.tracks[0] = _relative([(t, m) for t, _i, m in meta if m.type != "end_of_track"])
    out = io.BytesIO()
    song.save(file=out)
    return out.getvalue()


def _relative(events: list[tuple[int, object]]) -> object:
    """A mido track from (absolute tick, message), with delta times."""
    import mido

    track, last = mido.MidiTrack(), 0
    for tick, msg in events:
        if getattr(msg, "type", "") == "end_of_track":
            continue
        track.append(msg.copy(time=tick - last))  # type: ignore[attr-defined]
        last = tick
    track.append(mido.MetaMessage("end_of_track", time=0))
    return track


def bar_lengths(beats_s: np.ndarray, downbeats_s: np.ndarray, last_bar_beats: int) -> list[int]:
    """Per downbeat, the beats from it to the next one; the last bar counts as its time signature says."""
    counts = [
        int(np.count_nonzero((beats_s >= a - 1e-6) & (beats_s < b - 1e-6)))
        for a, b in itertools.pairwise(downbeats_s)
    ]
    return [*counts, last_bar_beats] if len(downbeats_s) else []


def beats_in_bar(numerator: int, denominator: int) -> int:
    """pretty_midi's count: a compound meter (6/8, 9/8, 12/8) counts its dotted quarters."""
    compound = denominator == 8 and numerator % 3 == 0 and numerator > 3
    return numerator // 3 if compound else numerator


def build_one(split: str, name: str, midi_bytes: bytes, index: int) -> Track | None:
    """The track of one MIDI file (rendered on first use, then read from the cache); None if left out."""
    import pretty_midi
    import soundfile as sf

    entry = CacheEntry.of(f"game{GAME_VERSION}:{name}:", midi_bytes)
    built, cached = entry.load()
    if built:
        return cached
    midi = entry.path("mid")
    midi.write_bytes(normalise(midi_bytes))
    pm = pretty_midi.PrettyMIDI(str(midi))
    beats = np.asarray(pm.get_beats())
    first_s = beats[beats < MAX_SECONDS]
    gaps = np.diff(first_s)
    out_of_range = len(gaps) > 0 and not (
        BEAT_RANGE_BPM[0] <= 60.0 / gaps.max() and 60.0 / gaps.min() <= BEAT_RANGE_BPM[1]
    )
    if pm.get_end_time() < MIN_SECONDS or out_of_range:
        return entry.store(None)
    wav = entry.path("wav")
    with tempfile.TemporaryDirectory() as tmp:
        full = Path(tmp) / "full.wav"
        render(midi, full, SOUNDFONTS[index % len(SOUNDFONTS)])
        audio, sr = sf.read(full, dtype="float32", always_2d=True)
    sf.write(wav, audio[: int(MAX_SECONDS * sr)], sr)
    cut_s = min(MAX_SECONDS, len(audio) / sr)
    downs = np.asarray(pm.get_downbeats())
    beats, downs = beats[beats < cut_s], downs[downs < cut_s]
    signatures = pm.time_signature_changes
    last = [s for s in signatures if s.time <= (downs[-1] if len(downs) else 0.0)]
    last_bar = beats_in_bar(last[-1].numerator, last[-1].denominator) if last else 4
    first = signatures[0] if signatures else None
    ibi = np.diff(beats)
    tempo_changes = len(pm.get_tempo_changes()[0])
    track = Track(
        name=name,
        split=split,
        audio=str(wav),
        beats_s=[round(float(b), 5) for b in beats],
        downbeats_s=[round(float(d), 5) for d in downs],
        beats_per_bar=bar_lengths(beats, downs, last_bar),
        meter=f"{first.numerator}/{first.denominator}" if first else "4/4",
        tempo_bpm=round(60.0 / float(np.median(ibi)), 3) if len(ibi) else 0.0,
        tempo_kind="steady" if tempo_changes <= 1 else "changes",
        tempo_source="midi",
        meter_stated=first is not None,
    )
    return entry.store(track)


def build(split: str | None = None) -> list[Track]:
    """The game splits' tracks (or one split's)."""
    out = []
    for index, (sp, name, body) in enumerate(game_midis()):
        if split in (None, sp) and (track := build_one(sp, name, body, index)) is not None:
            out.append(track)
    return out


if __name__ == "__main__":
    for t in build():
        stated = "stated" if t.meter_stated else "unstated"
        print(t.split, t.meter, stated, t.main_beats_per_bar, f"{t.tempo_bpm:6.1f}", t.tempo_kind, t.name)
