"""The game-music evaluation's truth: the MIDI file's own grid, read the way FluidSynth plays it."""

from __future__ import annotations

import io
import struct
import warnings

import mido
import numpy as np
import pretty_midi
import pytest

from bench.rhythm_game import bar_lengths, beats_in_bar, music_lumps, normalise


def _song(tempo_on_track: int, bpm: float = 90.0, signature: tuple[int, int] | None = (3, 4)) -> bytes:
    """A type-1 file: a conductor track and one note track; the tempo set on the track given."""
    song = mido.MidiFile(type=1, ticks_per_beat=480)
    conductor, notes = mido.MidiTrack(), mido.MidiTrack()
    song.tracks += [conductor, notes]
    if signature:
        conductor.append(mido.MetaMessage("time_signature", numerator=signature[0], denominator=signature[1]))
    (conductor if tempo_on_track == 0 else notes).append(
        mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(bpm), time=0)
    )
    for _ in range(24):
        notes.append(mido.Message("note_on", note=60, velocity=90, time=0))
        notes.append(mido.Message("note_off", note=60, velocity=0, time=480))
    out = io.BytesIO()
    song.save(file=out)
    return out.getvalue()


def _beats(midi: bytes) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.asarray(pretty_midi.PrettyMIDI(io.BytesIO(midi)).get_beats())


def test_a_tempo_set_on_a_later_track_times_the_truth_once_normalised() -> None:
    raw = _song(tempo_on_track=1)
    # pretty_midi reads tempi from the first track only: it would time these beats at its default 120.
    assert np.median(np.diff(_beats(raw))) == pytest.approx(0.5)
    fixed = normalise(raw)
    assert np.median(np.diff(_beats(fixed))) == pytest.approx(60 / 90)
    moved = [m.type for m in mido.MidiFile(file=io.BytesIO(fixed)).tracks[0]]
    assert moved.count("set_tempo") == 1 and moved[-1] == "end_of_track"
    notes = [m for m in mido.MidiFile(file=io.BytesIO(fixed)).tracks[1] if m.type == "note_on"]
    assert len(notes) == 24


def test_a_file_already_in_order_keeps_its_grid() -> None:
    raw = _song(tempo_on_track=0, bpm=150.0)
    np.testing.assert_allclose(_beats(normalise(raw)), _beats(raw))


def test_bar_lengths_count_the_beats_from_each_downbeat_and_the_last_bar_by_its_signature() -> None:
    beats = np.arange(0.0, 10.0, 0.5)
    downs = np.array([0.0, 1.5, 3.0, 5.0])
    assert bar_lengths(beats, downs, 4) == [3, 3, 4, 4]
    assert bar_lengths(beats, np.zeros(0), 4) == []


@pytest.mark.parametrize(
    ("signature", "beats"), [((4, 4), 4), ((3, 4), 3), ((6, 8), 2), ((9, 8), 3), ((12, 8), 4), ((3, 8), 3)]
)
def test_beats_in_a_bar_follow_pretty_midis_compound_rule(signature: tuple[int, int], beats: int) -> None:
    assert beats_in_bar(*signature) == beats


def _wad(lumps: list[tuple[str, bytes]]) -> bytes:
    body = b"".join(data for _, data in lumps)
    directory, offset = b"", 12
    for name, data in lumps:
        directory += struct.pack("<ii8s", offset, len(data), name.encode())
        offset += len(data)
    return struct.pack("<4sii", b"IWAD", len(lumps), 12 + len(body)) + body + directory


def test_music_lumps_are_the_midi_ones_in_directory_order() -> None:
    song = _song(0)
    wad = _wad([("D_E1M1", song), ("PLAYPAL", b"\0" * 30), ("D_MUSRAW", b"MUS\x1a...."), ("D_INTRO", song)])
    assert [name for name, _ in music_lumps(wad)] == ["D_E1M1", "D_INTRO"]
    assert music_lumps(wad)[0][1] == song
    with pytest.raises(ValueError, match="not a WAD"):
        music_lumps(b"RIFF" + wad[4:])
