"""Grids from what composers already have: a MIDI tempo map exported from their DAW, or a click track.

A MIDI file's tempo (set_tempo) and time-signature events, read with mido, give every beat exactly: beats
fall every 4/denominator quarter notes, or every dotted quarter in compound meters (6/8, 9/8, 12/8), and
a bar starts at each time signature and every bar length after it. The result is a `GridMap` with every beat
anchored, so it reproduces the map to the microsecond.

A map that does not fit the song is refused with the reason: one that ends well before or after the audio is
most likely the tempo map of another mix or another song.
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from wow_proto.grid import (
    MAX_BEATS,
    MAX_BEATS_PER_BAR,
    MAX_TEMPO_BPM,
    MIN_TEMPO_BPM,
    GridError,
    GridMap,
    grid_from_beats,
)

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
MAX_MIDI_BYTES = 4 * 1024 * 1024
LENGTH_TOLERANCE_S = 2.0
LENGTH_TOLERANCE_FRACTION = 0.05
MAX_BEAT_UNIT = 64
"""A time signature's denominator beyond 1/64 notes is no meter a show is set to."""


class TempoMapError(ValueError):
    """A tempo map or click track that cannot become this song's grid."""

    def __init__(self, message: str, reason: str) -> None:
        super().__init__(message)
        self.reason = reason


@dataclass(frozen=True)
class _Meter:
    tick: int
    numerator: int
    denominator: int


def _events(data: bytes):  # type: ignore[no-untyped-def]
    import mido
    from mido.midifiles.meta import KeySignatureError  # a key of 9 sharps: an Exception of its own

    if len(data) > MAX_MIDI_BYTES:
        raise TempoMapError(f"the MIDI file is larger than {MAX_MIDI_BYTES // 1024} KiB", "too-large")
    try:
        mf = mido.MidiFile(file=io.BytesIO(data))
        length_s = float(mf.length)
    except (OSError, EOFError, ValueError, KeyError, IndexError, TypeError, KeySignatureError) as exc:
        said = str(exc) or ("the file ends early" if isinstance(exc, EOFError) else type(exc).__name__)
        raise TempoMapError(f"not a readable MIDI file: {said}", "not-midi") from exc
    if mf.type == 2:
        raise TempoMapError("MIDI type 2 (independent sequences) has no single tempo map", "midi-type")
    if mf.ticks_per_beat <= 0:  # mido reads an SMPTE division (frames per second) as a negative count
        raise TempoMapError(
            "the MIDI file is timed in SMPTE frames, not beats, so it holds no tempo map; "
            "export it with a tempo (ticks per quarter note)",
            "midi-smpte",
        )
    tempos: list[tuple[int, int]] = [(0, 500_000)]
    meters: list[_Meter] = []
    end_tick = 0
    for track in mf.tracks:
        tick = 0
        for msg in track:
            tick += msg.time
            if msg.type == "set_tempo":
                tempos.append((tick, int(msg.tempo)))
            elif msg.type == "time_signature":
                meters.append(_checked_meter(tick, int(msg.numerator), int(msg.denominator)))
        end_tick = max(end_tick, tick)
    tempos.sort(key=lambda x: x[0])
    meters.sort(key=lambda m: m.tick)
    if not meters or meters[0].tick > 0:
        meters.insert(0, _Meter(0, 4, 4))  # the MIDI standard's default
    return mf.ticks_per_beat, tempos, meters, end_tick, length_s


def _checked_meter(tick: int, numerator: int, denominator: int) -> _Meter:
    """A time signature a grid can hold; the file's own bytes decide these, so they are checked."""
    if not 1 <= numerator <= MAX_BEATS_PER_BAR or not 1 <= denominator <= MAX_BEAT_UNIT:
        shown = denominator if denominator <= 1024 else f"2^{denominator.bit_length() - 1}"
        raise TempoMapError(
            f"the time signature {numerator}/{shown} at tick {tick} is no meter a grid holds "
            f"(1–{MAX_BEATS_PER_BAR} beats of a whole to a 1/{MAX_BEAT_UNIT} note)",
            "bad-meter",
        )
    return _Meter(tick, numerator, denominator)


def _seconds(ticks: F64, tpq: int, tempos: list[tuple[int, int]]) -> F64:
    """Ticks to seconds through the tempo map (tempo in µs per quarter note)."""
    at = np.array([t for t, _ in tempos], dtype=np.float64)
    us = np.array([u for _, u in tempos], dtype=np.float64)
    # Keep the last tempo set at each tick.
    at, keep = np.unique(at[::-1], return_index=True)
    us = us[::-1][keep]
    start_s = np.concatenate([[0.0], np.cumsum(np.diff(at) * us[:-1] / tpq / 1e6)])
    idx = np.searchsorted(at, ticks, side="right") - 1
    return np.asarray(start_s[idx] + (ticks - at[idx]) * us[idx] / tpq / 1e6, dtype=np.float64)


def _beat_ticks(tpq: int, meters: list[_Meter], end_tick: int) -> tuple[F64, I64, I64, tuple[I64, I64]]:
    """Every beat's tick, its place in the bar (1 = downbeat), its bar's length and its notation (the
    meter's denominator, and 3 tatums a beat when compound), meter by meter; the last meter runs to the
    file's last event."""
    ticks: list[F64] = []
    pos: list[I64] = []
    bpb: list[I64] = []
    units: list[I64] = []
    subs: list[I64] = []
    total = 0
    for i, m in enumerate(meters):
        last = i + 1 == len(meters)
        stop = end_tick if last else meters[i + 1].tick
        compound = m.numerator % 3 == 0 and m.numerator > 3 and m.denominator >= 8
        beat = tpq * 4 / m.denominator * (3 if compound else 1)
        per_bar = m.numerator // 3 if compound else m.numerator
        count = max(0, int(np.floor((stop - m.tick) / beat + (1e-6 if last else -1e-6))) + 1)
        total += count
        if total > MAX_BEATS:
            raise TempoMapError(f"the tempo map has more than {MAX_BEATS} beats", "too-many-beats")
        k = np.arange(count, dtype=np.int64)
        ticks.append(np.asarray(m.tick + k * beat, dtype=np.float64))
        pos.append(k % per_bar + 1)
        bpb.append(np.full(count, per_bar, dtype=np.int64))
        units.append(np.full(count, m.denominator, dtype=np.int64))
        subs.append(np.full(count, 3 if compound else 2, dtype=np.int64))
    notation = (np.concatenate(units), np.concatenate(subs))
    return np.concatenate(ticks), np.concatenate(pos), np.concatenate(bpb), notation


def _check_beat_tempi(times_s: F64) -> None:
    """Refuses beats closer or further apart than any grid holds (a 1/64 meter at 120 quarter notes a
    minute beats 1920 times a minute), rather than a grid that clamps them and says something else."""
    if len(times_s) < 2:
        return
    bpm = 60.0 / np.maximum(np.diff(times_s), 1e-9)
    lo, hi = MIN_TEMPO_BPM, MAX_TEMPO_BPM
    bad = np.flatnonzero((bpm <= lo) | (bpm > hi))
    if len(bad):
        i = int(bad[0])
        raise TempoMapError(
            f"the tempo map's beats {i + 1} and {i + 2} come at {bpm[i]:.0f} a minute "
            f"(a grid holds {lo:.0f}–{hi:.0f}): check its tempo and time signature",
            "tempo-range",
        )


def check_length(map_s: float, audio_s: float, what: str) -> None:
    tolerance = max(LENGTH_TOLERANCE_S, LENGTH_TOLERANCE_FRACTION * audio_s)
    if abs(map_s - audio_s) > tolerance:
        raise TempoMapError(
            f"the {what} lasts {map_s:.1f} s but the audio {audio_s:.1f} s "
            f"(more than {tolerance:.1f} s apart): "
            "it is probably the map of another mix; export it from the session of this master",
            "length-mismatch",
        )


def grid_from_midi(data: bytes, audio_duration_s: float, offset_s: float = 0.0) -> GridMap:
    """The MIDI file's tempo map as a grid on the audio's time (its time 0 at offset_s [s; track time])."""
    tpq, tempos, meters, end_tick, length_s = _events(data)
    check_length(length_s + offset_s, audio_duration_s, "tempo map")
    ticks, pos, bpb, (units, subs) = _beat_ticks(tpq, meters, end_tick)
    times = _seconds(ticks, tpq, tempos) + offset_s
    keep = (times >= 0) & (times <= audio_duration_s + 1e-6)
    _check_beat_tempi(times[keep])
    try:
        return grid_from_beats(times[keep], pos[keep], bpb[keep], "midi", (units[keep], subs[keep]))
    except GridError as exc:
        raise TempoMapError(f"the tempo map gives no usable grid: {exc}", "no-grid") from exc


def grid_from_click(mono: F32, sr: int) -> GridMap:
    """A click track's beats as a grid (the tracker's bars; a click rarely says where bar 1 is better)."""
    from wow_audio.rhythm import analyse_rhythm, section_notation

    r = analyse_rhythm(mono, sr)
    if not r.steady or len(r.beats_s) < 2:
        raise TempoMapError("no steady click was found in the file", "no-pulse")
    notation = section_notation(r.beats_s, r.sections)
    return grid_from_beats(r.beats_s, r.beat_positions, r.beats_per_bar, "click", notation)
