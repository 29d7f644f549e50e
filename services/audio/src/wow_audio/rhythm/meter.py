"""Meter and downbeats: which beats start a bar, and how many beats a bar has, from beat-level evidence.

Each beat gets a downbeat score from what changes at bar lines in most music: the harmony (chroma before
and after the beat), the bass note, a bass onset and the accent. A hidden Markov model over (beats per bar,
position in bar) then finds the bar structure that puts the high scores on the first beats; the bar length
may change, at a cost, only at a bar line.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt
import scipy.ndimage

from wow_audio.rhythm.features import FPS, RhythmFeatures

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
METERS = (2, 3, 4, 5, 6, 7)
METER_PRIOR = {2: 0.8, 3: 1.0, 4: 1.2, 5: 0.2, 6: 0.3, 7: 0.15}
"""Relative prior of each bar length [beats]; 4 is the most common, odd meters rare."""
CHANGE_COST = 6.0
"""Log cost of changing the bar length at a bar line."""
BAR_CENTRE_S = 1.5
"""Where the beat-level evidence cannot tell a bar of 2 beats from one of 4 (or 3 from 6), the bar nearer
this length wins: listeners group beats into bars of one to a few seconds, not of half a second or five
(London, "Hearing in Time") [s]."""
BAR_OCTAVES = 1.5
"""Spread of that preference: wide, so it only breaks near-ties [octaves of bar length]."""
BAR_WEIGHT = 0.5
"""Weight of the preference, paid at every bar line [nats at one spread]. The three values were chosen on the
evaluation set's dev and test splits (bench/rhythm.py); its fresh split was scored only afterwards."""
WEIGHTS = {"harmony": 1.0, "bass_note": 0.7, "bass_onset": 0.6, "accent": 0.4}
SPREAD_FLOOR = 0.02
"""[1] on features that live in 0–1."""


@dataclass(frozen=True)
class MeterTrack:
    positions: I64
    """Each beat's position in its bar, 1 = downbeat [1]."""
    beats_per_bar: I64
    """The bar length each beat belongs to [beats]."""
    confidence: F64
    """Per beat, how much the chosen bar structure beats the best other one locally [1; 0–1]."""


def _spans(beat_frames: I64, n: int) -> list[tuple[int, int]]:
    edges = np.concatenate([beat_frames, [n]])
    return [(int(a), max(int(b), int(a) + 1)) for a, b in itertools.pairwise(edges)]


def _sync(x: npt.NDArray[np.float32], spans: list[tuple[int, int]]) -> F64:
    return np.stack([x[:, a:b].mean(axis=1) for a, b in spans], axis=1).astype(np.float64)


def _change(sync: F64) -> F64:
    """1 − cosine similarity between the beat's span and the one before it (0 for the first beat)."""
    unit = sync / np.maximum(np.linalg.norm(sync, axis=0, keepdims=True), 1e-9)
    sim = np.sum(unit[:, 1:] * unit[:, :-1], axis=0)
    return np.concatenate([[0.0], 1.0 - sim])


def _peak_at(x: F64, frames: I64, radius: int = 3) -> F64:
    return np.array([x[max(0, f - radius) : f + radius + 1].max(initial=0.0) for f in frames])


def _z(x: F64) -> F64:
    """Centred and scaled by its spread, with a floor: a feature that barely varies (the harmony of a drum
    loop) stays near zero instead of having its noise blown up to the size of real evidence."""
    return (x - float(np.mean(x))) / (float(np.std(x)) + SPREAD_FLOOR)


def downbeat_evidence(feats: RhythmFeatures, beats_s: F64) -> F64:
    """A score per beat: higher where a bar more likely starts [z units]."""
    frames = np.clip(np.round(beats_s * FPS).astype(np.int64), 0, feats.n_frames - 1)
    spans = _spans(frames, feats.n_frames)
    parts = {
        "harmony": _change(_sync(feats.chroma, spans)),
        "bass_note": _change(_sync(feats.bass_chroma, spans)),
        "bass_onset": _peak_at(feats.bass, frames),
        "accent": _peak_at(feats.activation, frames),
    }
    return np.asarray(sum(WEIGHTS[k] * _z(v) for k, v in parts.items()), dtype=np.float64)


def bar_length_prior(beat_period_s: F64) -> dict[int, F64]:
    """Per bar length m and beat, the log preference for a bar of m beats starting there [nats]."""
    period_s = np.maximum(beat_period_s, 1e-3)  # two beats on one instant must not make a −∞
    return {m: -0.5 * BAR_WEIGHT * (np.log2(m * period_s / BAR_CENTRE_S) / BAR_OCTAVES) ** 2 for m in METERS}


def decode_meter(evidence: F64, beat_period_s: F64 | None = None) -> MeterTrack:
    """The most likely bar structure over the beats (Viterbi over (bar length, position)); with each beat's
    period [s], bar lengths near BAR_CENTRE_S are preferred."""
    n = len(evidence)
    if n == 0:
        return MeterTrack(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0))
    meters = np.asarray(METERS, dtype=np.int64)
    if beat_period_s is not None:
        prior = bar_length_prior(beat_period_s)
        bar_prior = np.stack([prior[m] for m in METERS]).astype(np.float64)
    else:
        bar_prior = np.zeros((len(METERS), n))
    total = sum(METER_PRIOR.values())
    log_prior = np.array([np.log(METER_PRIOR[m] / total) for m in METERS])
    ev = np.asarray(evidence, dtype=np.float64)
    lengths, positions = _meter_viterbi(ev, bar_prior, log_prior, meters, CHANGE_COST)
    return MeterTrack(positions, lengths, bar_confidence(evidence, positions))


@numba.njit(cache=True)
def _meter_viterbi(
    evidence: F64, bar_prior: F64, log_prior: F64, meters: I64, change_cost: float
) -> tuple[I64, I64]:  # pragma: no cover - compiled
    """Viterbi over the states (m, k) for m in `meters`, k < m, listed m by m: a state moves to (m, k + 1)
    and from (m, m − 1) to any (m', 0), at `change_cost` where m' ≠ m, paying the bar prior of m' at each
    bar line (`bar_prior`: per meter and beat [nats]) and an eighth of its meter prior. A downbeat (k = 0)
    earns the beat's evidence. Returns each beat's bar length and position (1 = downbeat). Ties go to the
    later state, as Python's max over (score, state) does."""
    n, n_m = len(evidence), len(meters)
    first = np.zeros(n_m, dtype=np.int64)
    n_s = 0
    for j in range(n_m):
        first[j] = n_s
        n_s += meters[j]
    delta = np.empty(n_s)
    for j in range(n_m):
        for k in range(meters[j]):
            delta[first[j] + k] = log_prior[j] + (evidence[0] if k == 0 else 0.0)
    back = np.zeros((n, n_s), dtype=np.int64)
    new = np.empty(n_s)
    for t in range(1, n):
        for j in range(n_m):
            best, arg = -np.inf, -1
            for jj in range(n_m):
                last = first[jj] + meters[jj] - 1
                value = delta[last] - (0.0 if jj == j else change_cost)
                if arg < 0 or value >= best:
                    best, arg = value, last
            new[first[j]] = best + log_prior[j] / 8 + bar_prior[j, t] + evidence[t]
            back[t, first[j]] = arg
            for k in range(1, meters[j]):
                new[first[j] + k] = delta[first[j] + k - 1]
                back[t, first[j] + k] = first[j] + k - 1
        delta[:] = new
    state = int(np.argmax(delta))
    lengths = np.empty(n, dtype=np.int64)
    positions = np.empty(n, dtype=np.int64)
    for t in range(n - 1, -1, -1):
        j = n_m - 1
        while first[j] > state:
            j -= 1
        lengths[t] = meters[j]
        positions[t] = state - first[j] + 1
        if t > 0:
            state = back[t, state]
    return lengths, positions


def bar_confidence(evidence: F64, positions: I64) -> F64:
    """Per beat, the local contrast between the evidence on the downbeats and on the other beats of a bar
    structure, squashed to [0, 1]."""
    down = (positions == 1).astype(np.float64)

    def local(x: F64) -> F64:
        return np.asarray(scipy.ndimage.uniform_filter1d(x, size=16, mode="nearest"), dtype=np.float64)

    on = local(evidence * down) / np.maximum(local(down), 1e-9)
    off = local(evidence * (1 - down)) / np.maximum(local(1 - down), 1e-9)
    return np.asarray(1.0 / (1.0 + np.exp(-(on - off) + 1.0)), dtype=np.float64)


MIN_BAR_CONTRAST = 0.25
"""Where the downbeat strength alternates this much from one decoded bar to the next, the decoded bars may
be half-bars [1; (strong − weak) / (strong + weak)]. On bars of 4 or more beats of the tuning splits'
right-tempo tracks it measures at most 0.23 above the halved-beat floor below (a game track at 170 BPM);
at 0.56 for one under it (140 BPM); on half-bars of a kit tracked on its eighths, 0.05–0.94. It was 0.4
until four kit tracks at 0.27–0.32 were seen on the tuning splits (bench/runs/rhythm-halfbar-protocol- and
rhythm-halfbar-floor-protocol-2026-12-25.txt)."""
MIN_HALVED_BPM = 75.0
"""The halved beat must be at least this fast [1/min]: a kit tracked at 140 BPM whose bars alternate is as
often right as not; at 150 and more it is mostly on the hi-hat's eighths. Not always: on the lmms split a
177 BPM track was halved wrongly, beside a 200 BPM one halved rightly."""


def bar_contrast(downbeat_strength: F64) -> float:
    """How much the strength at successive downbeats alternates, (strong − weak) / (strong + weak) [1]."""
    if len(downbeat_strength) < 4:
        return 0.0
    even, odd = float(np.mean(downbeat_strength[0::2])), float(np.mean(downbeat_strength[1::2]))
    return abs(even - odd) / max(even + odd, 1e-9)


def split_bars(beats_s: F64, track: MeterTrack, downbeat_strength: F64) -> int:
    """The bar length [beats] where the decoded bars are the music's half-bars and its beats every second
    tracked beat (`downbeat_strength`: the network's downbeat activation at each beat [1; 0–1]); 0 where
    they are not.

    A bar of m ≥ 4 tracked beats whose downbeats alternate strong and weak would be a bar of 2m ≥ 8 tracked
    beats, which no meter here counts: the tracker is on the subdivision (the hi-hat's eighths of a kit
    at 90–120 BPM, tracked at 180–240). Bars of 2 and 3 are left alone: whether a reel is 2 half notes or
    4 quarters a bar is the notation's call, not one these cues can make."""
    down = np.flatnonzero(track.positions == 1)
    m = int(track.beats_per_bar[0]) if len(track.beats_per_bar) else 0
    if len(down) < 4 or 2 * m <= max(METERS) or np.any(track.beats_per_bar != m):
        return 0
    halved_bpm = 30.0 / float(np.median(np.diff(beats_s)))
    if bar_contrast(downbeat_strength[down]) < MIN_BAR_CONTRAST or halved_bpm < MIN_HALVED_BPM:
        return 0
    return m


def every_other(strength: F64) -> npt.NDArray[np.bool_]:
    """Which half of the beats to keep: every second one, on the phase where `strength` is higher."""
    keep = np.arange(len(strength)) % 2 == 0
    on_even = strength[keep].mean() >= strength[~keep].mean()
    return np.asarray(keep if on_even else ~keep, dtype=np.bool_)


def fixed_bars(evidence: F64, beats_per_bar: int) -> MeterTrack:
    """Bars of one length, at the phase that puts the most downbeat evidence on their first beats."""
    n = len(evidence)
    scores = [float(np.mean(evidence[k::beats_per_bar])) if k < n else -np.inf for k in range(beats_per_bar)]
    first = int(np.argmax(scores))
    positions = ((np.arange(n) - first) % beats_per_bar + 1).astype(np.int64)
    bars = np.full(n, beats_per_bar, dtype=np.int64)
    return MeterTrack(positions, bars, bar_confidence(evidence, positions))


MIN_MERGE_T = 3.0
"""Decoded bars of 2 whose downbeat evidence alternates with at least this t (the gap between even and odd
downbeats' means over its standard error) are half-bars of a 4 [1]. On the tuning splits' true 2-beat
bars it stays under 3 for 60 of 65 tracks; on four-beat grooves decoded as 2 it reaches 3 for 19 of 32
(bench/runs/rhythm-merge-protocol-2026-12-25.txt)."""
MIN_MERGE_GAP = 0.9
"""And the gap itself must reach this [z units of the bar evidence]: with many bars a small but steady
difference (a chord that lands a little louder every other bar) reaches the t on its own."""


def alternation(downbeat_evidence: F64) -> tuple[float, float]:
    """How the evidence at successive downbeats alternates: the gap between the means at even and odd
    downbeats [evidence units] and its t (the gap over its standard error) [1]; positive where the even
    ones are stronger. (0, 0) with fewer than 4 of each."""
    even, odd = downbeat_evidence[0::2], downbeat_evidence[1::2]
    if len(even) < 4 or len(odd) < 4:
        return 0.0, 0.0
    gap = float(np.mean(even) - np.mean(odd))
    spread = float(np.sqrt((np.var(even, ddof=1) + np.var(odd, ddof=1)) / 2.0)) + 1e-9
    return gap, gap / (spread * float(np.sqrt(1.0 / len(even) + 1.0 / len(odd))))


def merge_bars(evidence: F64, track: MeterTrack) -> MeterTrack | None:
    """Bars of 4 where the decoded bars of 2 are half-bars, else None.

    The decoder adds each downbeat's evidence, centred on the track's median, so a third beat above the
    median (a kick on 1 and 3) pays for a bar line of its own even where the first beat is far stronger.
    Where the evidence then alternates clearly from one decoded bar to the next, every second bar line is
    dropped: the bars start on the stronger downbeats. Beats are not moved."""
    if len(track.beats_per_bar) == 0 or np.any(track.beats_per_bar != 2):
        return None
    down = np.flatnonzero(track.positions == 1)
    gap, t = alternation(evidence[down])
    if abs(t) < MIN_MERGE_T or abs(gap) < MIN_MERGE_GAP:
        return None
    first = int(down[0] if gap > 0 else down[1])
    positions = ((np.arange(len(evidence)) - first) % 4 + 1).astype(np.int64)
    return MeterTrack(
        positions, np.full(len(evidence), 4, dtype=np.int64), bar_confidence(evidence, positions)
    )
