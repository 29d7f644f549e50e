"""Grids from a composer's MIDI tempo map and from a click track; maps that do not fit are refused."""

from __future__ import annotations

import io
from pathlib import Path

import mido
import numpy as np
import pretty_midi
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from wow_audio.analysis.pipeline import mono_from_file
from wow_audio.tempo_map import TempoMapError, grid_from_click, grid_from_midi
from wow_proto.grid import grid_beats

from tests.support.audio import write_click_track


def _tempo_map(changes: list[tuple[int, float]], meters: list[tuple[int, int, int]], bars: int) -> bytes:
    """A type-1 MIDI file with tempo and meter changes at bar-aligned ticks, and a last event at the end."""
    tpq = 480
    track = mido.MidiTrack()
    events: list[tuple[int, mido.MetaMessage]] = []
    events += [(tick, mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(bpm))) for tick, bpm in changes]
    events += [
        (tick, mido.MetaMessage("time_signature", numerator=n, denominator=d)) for tick, n, d in meters
    ]
    end = bars * tpq * 4
    events.append((end, mido.MetaMessage("marker", text="end")))
    last = 0
    for tick, msg in sorted(events, key=lambda e: e[0]):
        track.append(msg.copy(time=tick - last))
        last = tick
    mf = mido.MidiFile(ticks_per_beat=tpq)
    mf.tracks.append(track)
    buf = io.BytesIO()
    mf.save(file=buf)
    return buf.getvalue()


def test_a_midi_tempo_map_becomes_the_grid_pretty_midi_reads() -> None:
    data = _tempo_map([(0, 100.0), (480 * 16, 140.0)], [(0, 4, 4), (480 * 24, 3, 4)], bars=40)
    pm = pretty_midi.PrettyMIDI(io.BytesIO(data))
    length = float(mido.MidiFile(file=io.BytesIO(data)).length)
    g = grid_from_midi(data, audio_duration_s=length)
    made = np.array(grid_beats(g, length).beats_s)
    truth = pm.get_beats()
    assert g.source == "midi"
    n = min(len(made), len(truth))
    assert np.allclose(made[:n], truth[:n], atol=1e-4)
    downs = made[np.array(grid_beats(g, length).beat_positions) == 1]
    # 4/4 bars of 2.4 s at 100 BPM, of 12/7 s at 140 BPM from bar 5, then 3/4 bars of 9/7 s from bar 7.
    expected = [0.0, 2.4, 4.8, 7.2, 9.6, 9.6 + 12 / 7, 9.6 + 24 / 7, 9.6 + 24 / 7 + 9 / 7]
    assert np.allclose(downs[: len(expected)], expected, atol=1e-4)


def test_a_compound_meter_is_labelled_as_notated_and_its_change_from_a_simple_one_is_a_new_segment() -> None:
    """2/4 and 6/8 both have two beats a bar; what differs is the beat's notation (a quarter in twos, a
    dotted quarter of eighths in threes), and the grid keeps it."""
    bar24, bar68 = 480 * 2, 480 * 3
    data = _tempo_map([(0, 120.0)], [(0, 2, 4), (bar24 * 4, 6, 8), (bar24 * 4 + bar68 * 4, 3, 8)], bars=8)
    length = float(mido.MidiFile(file=io.BytesIO(data)).length)
    g = grid_from_midi(data, audio_duration_s=length)
    meters = [(s.beats_per_bar, s.beat_unit, s.subdivision) for s in g.segments]
    assert meters == [(2, 4, 2), (2, 8, 3), (3, 8, 2)]
    assert [round(s.start_s, 6) for s in g.segments] == [0.0, 4.0, 10.0]  # 4 bars of 1 s, then 4 of 1.5 s


def test_a_tempo_map_of_another_length_or_not_midi_is_refused_with_the_reason() -> None:
    data = _tempo_map([(0, 120.0)], [(0, 4, 4)], bars=30)  # 60 s
    with pytest.raises(TempoMapError, match=r"lasts 60.0 s but the audio 180.0 s") as err:
        grid_from_midi(data, audio_duration_s=180.0)
    assert err.value.reason == "length-mismatch"
    with pytest.raises(TempoMapError) as err:
        grid_from_midi(b"MThd not really", audio_duration_s=60.0)
    assert err.value.reason == "not-midi"


def test_a_click_track_becomes_a_grid(tmp_path: Path) -> None:
    mono, sr = mono_from_file(write_click_track(tmp_path / "click.wav", duration_s=16.0))
    g = grid_from_click(mono, sr)
    beats = np.array(grid_beats(g, 16.0).beats_s)
    assert g.source == "click"
    phase = np.mod(beats - 0.5, 0.5)
    assert np.all(np.minimum(phase, 0.5 - phase) < 0.03)
    with pytest.raises(TempoMapError, match="no steady click"):
        grid_from_click(np.zeros(sr * 8, np.float32), sr)


def _with_meter_bytes(numerator: int, denominator_power: int) -> bytes:
    """A 3/4 map whose time signature's bytes are then set as a damaged or hostile file would set them."""
    raw = bytearray(_tempo_map([(0, 120.0)], [(0, 3, 4)], bars=8))
    at = raw.index(b"\xff\x58\x04") + 3
    raw[at], raw[at + 1] = numerator, denominator_power
    return bytes(raw)


@pytest.mark.timeout(30)  # a 1/2^255 meter once made the beat step vanish and the beat loop never end
@pytest.mark.parametrize(
    ("numerator", "power", "reason"),
    [
        (0, 2, "bad-meter"),
        (33, 2, "bad-meter"),
        (3, 7, "bad-meter"),
        (3, 255, "bad-meter"),
        (3, 6, "tempo-range"),
    ],
)
def test_a_time_signature_no_grid_holds_is_refused(numerator: int, power: int, reason: str) -> None:
    with pytest.raises(TempoMapError) as err:
        grid_from_midi(_with_meter_bytes(numerator, power), audio_duration_s=16.0)
    assert err.value.reason == reason
    assert len(str(err.value)) < 200  # 2^255 is not printed in full


def test_a_key_signature_no_key_has_is_refused_as_not_midi() -> None:
    """mido raises its own KeySignatureError (an Exception, no ValueError) for 9 sharps: it was a 500."""
    raw = bytearray(_with_meter_bytes(9, 39))
    at = raw.index(b"\xff\x58\x04")
    raw[at + 1] = 0x59  # the time signature's bytes read as a key signature: 9 sharps, mode 39
    with pytest.raises(TempoMapError) as err:
        grid_from_midi(bytes(raw), audio_duration_s=16.0)
    assert err.value.reason == "not-midi"


def test_an_smpte_timed_file_and_a_cut_header_are_refused_with_the_reason() -> None:
    raw = bytearray(_tempo_map([(0, 120.0)], [(0, 4, 4)], bars=8))
    raw[12:14] = bytes([0xE7, 0x28])  # division: −25 frames a second, 40 ticks a frame
    with pytest.raises(TempoMapError) as err:
        grid_from_midi(bytes(raw), audio_duration_s=16.0)
    assert err.value.reason == "midi-smpte"
    with pytest.raises(TempoMapError, match="ends early") as err:
        grid_from_midi(bytes(raw[:14]), audio_duration_s=16.0)
    assert err.value.reason == "not-midi"


@settings(max_examples=1000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.integers(0, 60), st.integers(0, 255)), min_size=1, max_size=4))
def test_a_damaged_midi_file_gives_a_grid_or_a_reason_and_nothing_else(damage: list[tuple[int, int]]) -> None:
    """Bytes changed in the headers and the meta events at the start, where the tempo map lives."""
    raw = bytearray(_tempo_map([(0, 100.0), (480 * 16, 140.0)], [(0, 4, 4), (480 * 24, 6, 8)], bars=24))
    for at, value in damage:
        raw[at % len(raw)] = value
    try:
        grid = grid_from_midi(bytes(raw), audio_duration_s=48.0)
    except TempoMapError as exc:
        reason = exc.reason
    else:
        assert grid.source == "midi" and grid.segments
        return
    assert reason
