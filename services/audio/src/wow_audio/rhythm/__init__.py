"""Rhythm analysis: tempo, beats, downbeats, meter and confidence, behind a pluggable backend.

The default backend ("wow", this package, MIT like the rest of the project) needs nothing but numpy, scipy,
librosa and numba. `backends.py` lists the others and their licences.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from wow_proto.grid import section_tatums

from wow_audio.rhythm import model
from wow_audio.rhythm.beats import (
    MAX_BPM,
    NETWORK_PRIOR_OCTAVES,
    WindowedACF,
    periodicity,
    track_beats,
)
from wow_audio.rhythm.features import FPS, RhythmFeatures, rhythm_features
from wow_audio.rhythm.meter import (
    MeterTrack,
    decode_meter,
    downbeat_evidence,
    every_other,
    fixed_bars,
    merge_bars,
    split_bars,
)
from wow_audio.rhythm.tatum import subdivisions

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
MIN_SALIENCE = 0.09
"""Below this beat salience (activation on the beats against half-way between them) the track has no steady
pulse: noise, pads and ambient textures score about 0.05, the quietest scored music 0.12."""
NET_MIN_BEAT_LEVEL = 0.32
"""With the network, a track has a pulse when its beat activation on the tracked beats reaches this
(median): white noise gives 0.23, a pad 0.01, the quietest scored music 0.41."""
MIN_PERIODICITY = 0.10
"""With the network, a track has a pulse only when its activation is also periodic at the beat
(`beats.periodicity`). The tuning splits' scored music that passes the level test measures 0.08–0.92; the
one track under this (0.083) was tracked at the wrong tempo. Of 54 noises and random clicks (8–150 s) that
the level test alone took for music, 6 reach it, five of them 8 s long (`bench/rhythm_pulse.py`; the
choice: bench/runs/rhythm-pulse-protocol-2026-12-24.txt)."""
CLEAR_PERIODICITY = 0.12
"""An activation at least this periodic at its beat needs only NET_MIN_PERIODIC_LEVEL: of 128 noises and
click signals none longer than 8 s reaches it, and quiet music (a sparse ragtime lead sheet at 0.29, a
game track at 0.30) does (bench/runs/rhythm-pulse2-protocol-2026-12-25.txt) [1]."""
NET_MIN_PERIODIC_LEVEL = 0.25
"""The beat level a clearly periodic activation needs [1]. Noises of 20 s and more measure 0.18–0.29, random
clicks up to 0.53: level alone does not tell them from music, periodicity does."""
NET_WEIGHT = 0.5
"""Share of the network's downbeat log-odds in the bar evidence; the rest is the harmony and bass evidence."""
SECTION_BARS = 8
"""Confidence and tempo are reported for sections of about this many bars."""


@dataclass(frozen=True)
class Section:
    start_s: float
    end_s: float
    tempo_bpm: float
    beats_per_bar: int
    confidence: float
    subdivision: int = 2
    """Tatums in each beat: 3 where the beats divide in three (a compound meter), else 2 (also where a
    backend does not say) [1]."""


@dataclass(frozen=True)
class PulseEvidence:
    """What the network's pulse verdict was drawn from."""

    level: float
    """Median beat activation on the tracked beats [1; 0–1]."""
    periodicity: float
    """The activation's autocorrelation at the beat period over its median (`beats.periodicity`) [1]."""

    @property
    def heard(self) -> bool:
        """A steady pulse: strong on the tracked beats (noise and pads are weak on them) and periodic at
        their period (random clicks are strong wherever a tracker puts its beats); or clearly periodic at
        it, and not as weak as noise."""
        plain = self.level >= NET_MIN_BEAT_LEVEL and self.periodicity >= MIN_PERIODICITY
        return plain or (self.level >= NET_MIN_PERIODIC_LEVEL and self.periodicity >= CLEAR_PERIODICITY)


@dataclass(frozen=True)
class RhythmResult:
    tempo_bpm: float
    """Median tempo; 0 when no steady pulse was found [1/min]."""
    beats_s: F64
    beat_positions: I64
    beats_per_bar: I64
    confidence: F64
    """Per beat [1; 0–1]."""
    steady: bool
    sections: list[Section]
    pulse: PulseEvidence | None = None
    """The network chain's pulse evidence; None where no network ran or too few beats were found."""

    @property
    def downbeats_s(self) -> F64:
        return np.asarray(self.beats_s[self.beat_positions == 1], dtype=np.float64)

    @property
    def main_beats_per_bar(self) -> int:
        if len(self.beats_per_bar) == 0:
            return 0
        values, counts = np.unique(self.beats_per_bar, return_counts=True)
        return int(values[np.argmax(counts)])

    @classmethod
    def no_pulse(cls, duration_s: float, pulse: PulseEvidence | None = None) -> RhythmResult:
        empty = np.zeros(0)
        none = np.zeros(0, dtype=np.int64)
        return cls(0.0, empty, none, none, empty, False, [Section(0.0, duration_s, 0.0, 0, 0.0)], pulse)


def section_notation(beats_s: F64, sections: list[Section]) -> tuple[I64, I64]:
    """Each beat's notated value and tatums (as ``wow_proto.grid.grid_from_beats`` takes them) from its
    section's division: a beat in three is written as a dotted quarter of three eighths (beat unit 8, as
    6/8 counts it), a beat in two as a quarter."""
    starts = np.array([s.start_s for s in sections], dtype=np.float64)
    subs = section_tatums(beats_s, starts, [s.subdivision for s in sections])
    return np.where(subs == 3, 8, 4).astype(np.int64), subs


def beat_salience(activation: F64, beats_s: F64) -> F64:
    """Per beat, (on − off) / (on + off): the activation's peak on the beat against half-way to the next."""
    frames = np.clip(np.round(beats_s * FPS).astype(np.int64), 0, len(activation) - 1)
    nxt = np.concatenate([frames[1:], frames[-1:] + (frames[-1:] - frames[-2:-1] if len(frames) > 1 else 0)])
    mids = np.clip((frames + nxt) // 2, 0, len(activation) - 1)

    on, off = _peaks_at(activation, frames), _peaks_at(activation, mids)
    return np.asarray((on - off) / (on + off + 1e-9), dtype=np.float64)


def _sections(
    beats_s: F64, bpb: I64, conf: F64, duration_s: float, onsets: F64, windows: WindowedACF | None = None
) -> list[Section]:
    """Sections of about SECTION_BARS bars. With the windowed autocorrelation of the network's beat
    activation, a section is only as sure as its own stretch of activation is periodic at its beat
    (`section_periodicity`): a stretch of noise or clicks inside a song keeps the grid that carries across
    it, at a low confidence."""
    out: list[Section] = []
    step = SECTION_BARS * max(int(np.median(bpb)) if len(bpb) else 4, 1)
    starts = range(0, len(beats_s), step)
    tatums = subdivisions(onsets, beats_s, np.asarray(starts, dtype=np.int64))
    for lo, tatum in zip(starts, tatums, strict=True):
        hi = min(lo + step, len(beats_s))
        seg = beats_s[lo:hi]
        ibi = np.diff(beats_s[lo : min(hi + 1, len(beats_s))])
        values, counts = np.unique(bpb[lo:hi], return_counts=True)
        sure = float(np.mean(conf[lo:hi]))
        if windows is not None and len(ibi):
            sure *= section_periodicity(
                windows, float(seg[0]), float(seg[-1] + ibi[-1]), float(np.median(ibi))
            )
        out.append(
            Section(
                start_s=float(seg[0]) if lo else 0.0,
                end_s=float(beats_s[hi]) if hi < len(beats_s) else duration_s,
                tempo_bpm=60.0 / float(np.median(ibi)) if len(ibi) else 0.0,
                beats_per_bar=int(values[np.argmax(counts)]),
                confidence=float(np.clip(sure, 0.0, 1.0)),
                subdivision=int(tatum),
            )
        )
    return out


FULL_PERIODICITY = 0.3
"""A section whose activation is this periodic at its beat (rendered bands and most scored music are more)
is fully sure of its pulse; less, and its confidence falls in proportion [1]."""


def section_periodicity(windows: WindowedACF, start_s: float, end_s: float, period_s: float) -> float:
    """How periodic the activation between two instants is at a beat period, as a share of
    FULL_PERIODICITY [1; 0–1]: from the track's own autocorrelation windows centred between them (those
    near its edges also hear a little of the music either side)."""
    lo, hi = max(0, int(start_s * FPS)), min(windows.n_frames, int(end_s * FPS))
    if hi - lo < 4 * period_s * FPS:
        return 1.0  # too short to judge on its own: the whole track's verdict stands
    value = periodicity(windows.mean(lo, hi), period_s * FPS)
    return float(np.clip(value / FULL_PERIODICITY, 0.0, 1.0))


def analyse_features(feats: RhythmFeatures) -> RhythmResult:
    """The default backend on precomputed features: the network's activations when its weights are
    installed, else the spectral-flux activation and hand-made downbeat evidence."""
    net = model.available() and feats.log_bands is not None
    onsets = feats.activation
    if net:
        beat_act, down_act = model.activations(feats.log_bands)  # type: ignore[arg-type]
        feats = dataclasses.replace(feats, activation=beat_act.astype(np.float64))
    beats = track_beats(feats, 0.0, NETWORK_PRIOR_OCTAVES) if net else track_beats(feats)
    if len(beats.beats_s) < 4:
        return RhythmResult.no_pulse(feats.duration_s)
    times = within_sound(beats.beats_s, onsets)
    if len(times) < 4:
        return RhythmResult.no_pulse(feats.duration_s)
    level = float(np.median(_peaks(feats.activation, times)))
    pulse = PulseEvidence(level, beats.periodicity) if net else None
    if pulse is not None and not pulse.heard:
        return RhythmResult.no_pulse(feats.duration_s, pulse)
    times, salience = undouble(feats.activation, times)
    if float(np.median(salience)) < MIN_SALIENCE and not net:
        return RhythmResult.no_pulse(feats.duration_s)
    evidence = _bar_evidence(feats, times, down_act if net else None)
    meter = decode_meter(evidence, beat_periods_s(times))
    if net:
        # Two corrections of the decoded bars' level, on different bars: merging takes bars of 2, the
        # half-bar split bars of 4 or more.
        meter = merge_bars(evidence, meter) or meter
        times, salience, meter = _unsplit_bars(feats, times, salience, meter, down_act)
    tempo = 60.0 / float(np.median(np.diff(times)))
    # A beat is as sure as the pulse under it and the bar structure around it.
    conf = np.sqrt(np.clip(salience / 0.5, 0.0, 1.0) * meter.confidence)
    return RhythmResult(
        tempo_bpm=tempo,
        beats_s=times,
        beat_positions=meter.positions,
        beats_per_bar=meter.beats_per_bar,
        confidence=conf,
        steady=True,
        sections=_sections(
            times, meter.beats_per_bar, conf, feats.duration_s, onsets, beats.acf if net else None
        ),
        pulse=pulse,
    )


ONSET_LEVEL = 0.05
"""An onset, for where the music starts and ends: spectral flux at this share of its 99th percentile [1]."""
LEAD_IN_S = 0.1
"""A beat this early before the first onset is the first note's own (it is refined to the note's peak) [s]."""


def within_sound(beats_s: F64, onsets: F64) -> F64:
    """The beats from the first onset to one beat after the last: the decoder runs its grid to both ends of
    the signal, through the lead-in and the ring-out and silence after the last note, where no listener
    hears a beat. A silence inside the music keeps its beats (the grid carries across a break)."""
    sounding = np.flatnonzero(onsets >= ONSET_LEVEL)
    if len(sounding) == 0 or len(beats_s) < 2:
        return beats_s
    period_s = float(np.median(np.diff(beats_s)))
    first_s, last_s = sounding[0] / FPS, sounding[-1] / FPS
    keep = (beats_s >= first_s - LEAD_IN_S) & (beats_s <= last_s + period_s)
    kept = np.asarray(beats_s[keep], dtype=np.float64)
    # A beat after the last note has no onset to sit on: the activation's ripple in the ring-out would
    # place it. The grid runs on at its tempo from the last beat that had music under it.
    after = np.flatnonzero(kept > last_s + LEAD_IN_S)
    if len(after) and after[0] > 0:
        steps = np.arange(1, len(after) + 1)
        kept[after] = kept[after[0] - 1] + steps * period_s
    return kept


def undouble(activation: F64, beats_s: F64) -> tuple[F64, F64]:
    """The beats and their salience, doubled when the activation is as strong half-way between the beats
    as on them (the tracker took every other beat) and the doubled grid is strong on its own beats, but
    never faster than the tracker's MAX_BPM: past it the "half-way" peaks are subdivisions, not beats."""
    salience = beat_salience(activation, beats_s)
    if float(np.median(salience)) >= MIN_SALIENCE or len(beats_s) < 2:
        return beats_s, salience
    if 60.0 / (float(np.median(np.diff(beats_s))) / 2) > MAX_BPM:
        return beats_s, salience
    doubled = np.sort(np.concatenate([beats_s, (beats_s[1:] + beats_s[:-1]) / 2]))
    doubled_salience = beat_salience(activation, doubled)
    if float(np.median(doubled_salience)) >= MIN_SALIENCE:
        return doubled, doubled_salience
    return beats_s, salience


def beat_periods_s(beats_s: F64) -> F64:
    """Each beat's period: the interval to the next beat (the last beat repeats the one before) [s]."""
    ibi = np.diff(beats_s)
    return np.concatenate([ibi, ibi[-1:]]) if len(ibi) else np.ones_like(beats_s)


def _peaks_at(activation: F64 | F32, frames: I64) -> F64:
    """The activation's maximum within ±2 frames (±20 ms) of each frame."""
    return np.array([activation[max(0, f - 2) : f + 3].max(initial=0.0) for f in frames], dtype=np.float64)


def _peaks(activation: F64 | F32, beats_s: F64) -> F64:
    """The activation's maximum within ±20 ms of each beat."""
    return _peaks_at(activation, np.clip(np.round(beats_s * FPS).astype(np.int64), 0, len(activation) - 1))


def _unsplit_bars(
    feats: RhythmFeatures, times: F64, salience: F64, meter: MeterTrack, down_act: F32
) -> tuple[F64, F64, MeterTrack]:
    """The beats, their salience and the bars, with every second beat dropped (the half where the beat
    activation is weaker) where the network's downbeats say the decoded bars are half-bars of a
    subdivision (`meter.split_bars`); the bars are then placed again on the beats that are left."""
    beats_per_bar = split_bars(times, meter, _peaks(down_act, times))
    if not beats_per_bar:
        return times, salience, meter
    times = times[every_other(_peaks(feats.activation, times))]
    bars = fixed_bars(_bar_evidence(feats, times, down_act), beats_per_bar)
    return times, beat_salience(feats.activation, times), bars


def _bar_evidence(feats: RhythmFeatures, beats_s: F64, down_act: F32 | None) -> F64:
    """Per beat, the log-odds that a bar starts there: the harmony and bass evidence, and with the network
    its downbeat activation."""
    evidence = downbeat_evidence(feats, beats_s)
    if down_act is None:
        return evidence
    return NET_WEIGHT * _network_evidence(down_act, beats_s) + (1 - NET_WEIGHT) * evidence


def _network_evidence(down_act: F32, beats_s: F64) -> F64:
    """Log-odds that each beat is a downbeat, from the network's activation near it."""
    p = np.clip(_peaks(down_act, beats_s), 1e-3, 1 - 1e-3)
    odds = np.log(p / (1 - p))
    # Relative to the track's own level, as the other evidence is: where the network calls every beat a
    # downbeat (a click track, music unlike what it learned from), it says nothing about the bar.
    return np.asarray(odds - np.median(odds), dtype=np.float64)


MIN_TRACK_S = 4.0
"""Shorter than this, a track has too few beats to tell a pulse from chance [s]."""


def analyse_rhythm(mono: F32, sr: int) -> RhythmResult:
    if len(mono) < MIN_TRACK_S * sr:
        return RhythmResult.no_pulse(len(mono) / sr)
    return analyse_features(rhythm_features(mono, sr))
