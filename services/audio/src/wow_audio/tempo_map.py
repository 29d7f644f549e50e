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
from wow_proto.grid import GridError, GridMap, grid_from_beats

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
MAX_MIDI_BYTES = 4 * 1024 * 1024
LENGTH_TOLERANCE_S = 2.0
LENGTH_TOLERANCE_FRACTION = 0.05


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

    if len(data) > MAX_MIDI_BYTES:
        raise TempoMapError(f"the MIDI file is larger than {MAX_MIDI_BYTES // 1024} KiB", "too-large")
    try:
        mf = mido.MidiFile(file=io.BytesIO(data))
        length_s = float(mf.length)
    except (OSError, EOFError, ValueError, KeyError, IndexError, TypeError) as exc:
        raise TempoMapError(f"not a readable MIDI file: {exc}", "not-midi") from exc
    if mf.type == 2:
        raise TempoMapError("MIDI type 2 (independent sequences) has no single tempo map", "midi-type")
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
                meters.append(_Meter(tick, int(msg.numerator), int(msg.denominator)))
        end_tick = max(end_tick, tick)
    tempos.sort(key=lambda x: x[0])
    meters.sort(key=lambda m: m.tick)
    if not meters or meters[0].tick > 0:
        meters.insert(0, _Meter(0, 4, 4))  # the MIDI standard's default
    return mf.ticks_per_beat, tempos, meters, end_tick, length_s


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


def _beat_ticks(tpq: int, meters: list[_Meter], end_tick: int) -> tuple[F64, I64, I64]:
    ticks: list[float] = []
    pos: list[int] = []
    bpb: list[int] = []
    for i, m in enumerate(meters):
        stop = meters[i + 1].tick if i + 1 < len(meters) else end_tick
        compound = m.numerator % 3 == 0 and m.numerator > 3 and m.denominator >= 8
        beat = tpq * 4 / m.denominator * (3 if compound else 1)
        per_bar = m.numerator // 3 if compound else m.numerator
        t = float(m.tick)
        k = 0
        while t < stop - 1e-6 or (i + 1 == len(meters) and t <= stop + 1e-6):
            ticks.append(t)
            pos.append(k % per_bar + 1)
            bpb.append(per_bar)
            k += 1
            t = m.tick + k * beat
    return np.asarray(ticks), np.asarray(pos, dtype=np.int64), np.asarray(bpb, dtype=np.int64)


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
    ticks, pos, bpb = _beat_ticks(tpq, meters, end_tick)
    times = _seconds(ticks, tpq, tempos) + offset_s
    keep = (times >= 0) & (times <= audio_duration_s + 1e-6)
    try:
        return grid_from_beats(times[keep], pos[keep], bpb[keep], source="midi")
    except GridError as exc:
        raise TempoMapError(f"the tempo map gives no usable grid: {exc}", "no-grid") from exc


def grid_from_click(mono: F32, sr: int) -> GridMap:
    """A click track's beats as a grid (the tracker's bars; a click rarely says where bar 1 is better)."""
    from wow_audio.rhythm import analyse_rhythm

    r = analyse_rhythm(mono, sr)
    if not r.steady or len(r.beats_s) < 2:
        raise TempoMapError("no steady click was found in the file", "no-pulse")
    return grid_from_beats(r.beats_s, r.beat_positions, r.beats_per_bar, source="click")
