"""Tempo and beats: a comb-filtered tempogram picks the metrical level, a bar-pointer-style HMM tracks it.

The beat model is the beat-period state space of Krebs, Böck and Widmer (ISMIR 2015), as madmom's DBN uses
it: a state is (beat period τ in frames, position within the beat); the position advances one frame a frame,
the period may change only at a beat, with a cost that grows with the relative tempo change; a state near
the start of a beat expects onset activity. It is decoded with Viterbi in one pass (numba), written here
from the published model.

The period range is centred on the global tempo estimate, which settles the metrical level: a range over the
whole 55–215 BPM span lets a tracker driven by raw spectral flux lock to the eighth notes.
"""

from __future__ import annotations

from dataclasses import dataclass

import librosa
import numba
import numpy as np
import numpy.typing as npt

from wow_audio.analysis.tempo import AC_SIZE_S, COLUMNS_PER_CHUNK, column_mean, tempogram_columns
from wow_audio.rhythm.features import FPS, HOP, SR_HZ, RhythmFeatures

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
F32 = npt.NDArray[np.float32]
MIN_BPM = 40.0
MAX_BPM = 240.0
PRIOR_BPM = 115.0
PRIOR_OCTAVES = 1.3
"""Log-normal prior on the beat tempo of the spectral-flux activation: centre and spread [octaves]."""
NETWORK_PRIOR_OCTAVES = 4.0
"""The same for the network's activation: nearly flat (measured on the dev split, bench/rhythm.py)."""
RANGE = (0.72, 1.38)
"""The decoded periods span this fraction of the global estimate (tempo changes of ±25–35 %)."""
TRANSITION_LAMBDA = 100.0
ACF_STRIDE = 8
"""Every this many frames (80 ms) a windowed autocorrelation joins the mean: it changes slowly."""
MAX_CHANGE = 0.12
"""Largest tempo change from one beat to the next the decoder considers (its cost, λ·0.12 = 12 nats, is
more than any beat's evidence can repay) [1]."""
OBS_LAMBDA = 16
"""A beat's first 1/OBS_LAMBDA of positions are its "beat" states."""
CALIBRATION_S = -0.012
"""Systematic offset of the spectral-flux chain, measured on clean renders and subtracted from every beat
[s]; the network is trained on the true beat frames and needs none."""


@dataclass(frozen=True)
class BeatTrack:
    tempo_bpm: float
    """Global tempo: the median beat rate [1/min]."""
    beats_s: F64
    """[s; track time]"""
    strength: F64
    """Activation at each beat [1; 0–1]."""
    pulse_clarity: float
    """How strongly the activation is periodic at the tracked period [1; 0–1]."""
    periodicity: float = 0.0
    """How far the activation's autocorrelation at the tracked beat period stands above its median over
    a quarter to four periods (`periodicity`) [1]."""
    acf: WindowedACF | None = None
    """The windowed autocorrelations the tempo was read from, for judging stretches of the track."""


@dataclass(frozen=True)
class WindowedACF:
    """The activation's windowed autocorrelations (8 s windows, lags 0 … 8 s), one every ACF_STRIDE
    frames, each unit at its peak: kept, so a stretch of the track is judged from the same windows as the
    whole (a section's periodicity) without computing them again."""

    columns: F32
    """Column j, centred on frame j·ACF_STRIDE, × lag [1]."""
    n_frames: int
    """Frames of the activation they were taken from."""

    def mean(self, lo_frame: int = 0, hi_frame: int | None = None) -> F64:
        """The mean autocorrelation of the windows centred in [lo_frame, hi_frame), unit at lag 0 [1]."""
        first = -(-max(lo_frame, 0) // ACF_STRIDE)
        last = len(self.columns) if hi_frame is None else -(-max(hi_frame, 0) // ACF_STRIDE)
        chosen = self.columns[first:last]
        chunks = (chosen[i : i + COLUMNS_PER_CHUNK] for i in range(0, len(chosen), COLUMNS_PER_CHUNK))
        acf = column_mean(chunks, self.columns.shape[1])
        return acf / acf[0] if acf[0] > 0 else acf


def windowed_acf(activation: F64) -> WindowedACF:
    """The activation's `WindowedACF` (librosa's tempogram columns at the rhythm frame rate), filled a
    chunk at a time into one array (float32: about 72 MB for a 30-minute track)."""
    lags = int(librosa.time_to_frames(AC_SIZE_S, sr=SR_HZ, hop_length=HOP))
    columns = np.empty((-(-len(activation) // ACF_STRIDE), lags), dtype=np.float32)
    at = 0
    for chunk in tempogram_columns(activation.astype(np.float32), SR_HZ, HOP, stride=ACF_STRIDE):
        columns[at : at + len(chunk)] = chunk
        at += len(chunk)
    return WindowedACF(columns, len(activation))


def global_acf(activation: F64) -> F64:
    """Mean windowed autocorrelation (8 s windows, every ACF_STRIDE-th frame) of the activation, lags
    0 … 8 s, unit at lag 0: local windows follow tempo changes that one whole-track autocorrelation smears."""
    return windowed_acf(activation).mean()


def tempo_candidates(acf: F64, prior_octaves: float = PRIOR_OCTAVES) -> tuple[F64, F64]:
    """Comb score per beat period (frames): the ACF at the period and its multiples, under the tempo prior."""
    lags = np.arange(int(FPS * 60 / MAX_BPM), int(FPS * 60 / MIN_BPM) + 1)
    score = np.zeros(len(lags))
    for k, weight in ((1, 1.0), (2, 0.5), (3, 0.33), (4, 0.25)):
        idx = lags * k
        ok = idx < len(acf)
        score[ok] += weight * _peak_near(acf, idx[ok])
    bpm = 60.0 * FPS / lags
    prior = np.exp(-0.5 * (np.log2(bpm / PRIOR_BPM) / prior_octaves) ** 2)
    return lags.astype(np.float64), score * prior


def _peak_near(acf: F64, idx: npt.NDArray[np.intp]) -> F64:
    """The ACF's maximum within ±1 frame of each lag (the true period falls between frames)."""
    lo = np.clip(idx - 1, 0, len(acf) - 1)
    hi = np.clip(idx + 1, 0, len(acf) - 1)
    return np.maximum(np.maximum(acf[lo], acf[idx]), acf[hi])


def period_from_acf(acf: F64, prior_octaves: float = PRIOR_OCTAVES) -> tuple[float, float]:
    """The global beat period [frames] and the pulse clarity (the ACF at that period) [1], from the
    activation's `global_acf`."""
    lags, score = tempo_candidates(acf, prior_octaves)
    best = int(np.argmax(score))
    lag = lags[best]
    # Parabolic refinement of the period on the ACF itself.
    i = int(lag)
    if 1 <= i < len(acf) - 1:
        a, b, c = acf[i - 1], acf[i], acf[i + 1]
        denom = a - 2 * b + c
        if denom < 0:
            lag = i + 0.5 * (a - c) / denom
    clarity = float(np.clip(_peak_near(acf, np.array([round(lag)]))[0], 0.0, 1.0))
    return float(lag), clarity


def periodicity(acf: F64, period: float) -> float:
    """The ACF at a beat period [frames] less its median over lags of ¼ to 4 periods [1].

    An activation that fires at random instants (rain, applause, crackle: the network answers each as an
    onset) has a nearly flat ACF, so this is near 0 however many of its spikes a flexible tracker lines up
    on; music's ACF peaks at its beat. Beat activation level alone cannot tell the two apart."""
    if period < 1 or len(acf) < 3:
        return 0.0
    top = min(len(acf), int(4 * period))
    lags = np.arange(max(1, int(period / 4)), top)
    centre = min(round(period), len(acf) - 2)
    if len(lags) == 0:
        return 0.0
    return float(_peak_near(acf, np.array([centre]))[0] - np.median(acf[lags]))


@numba.njit(cache=True)
def _viterbi(  # noqa: PLR0912 - one compiled loop nest
    log_beat: F64, log_nobeat: F64, periods: I64, log_trans: F64, obs_frac: int, reach: int
) -> I64:  # pragma: no cover - compiled
    n_frames = log_beat.shape[0]
    n_p = periods.shape[0]
    first = np.zeros(n_p + 1, dtype=np.int64)
    for j in range(n_p):
        first[j + 1] = first[j] + periods[j]
    n_states = first[n_p]
    delta = np.zeros(n_states)
    new = np.empty(n_states)
    back_period = np.zeros((n_frames, n_p), dtype=np.int16)
    for t in range(n_frames):
        for j in range(n_p):
            base = first[j]
            tau = periods[j]
            # Entering position 0 of period j from the last position of any period i.
            best = -1e300
            arg = j
            # Only periods within MAX_CHANGE of this one: farther jumps cost more than any path can gain.
            for i in range(max(0, j - reach), min(n_p, j + reach + 1)):
                v = delta[first[i] + periods[i] - 1] + log_trans[i, j]
                if v > best:
                    best = v
                    arg = i
            back_period[t, j] = arg
            beat_states = max(1, tau // obs_frac)
            new[base] = best + log_beat[t]
            # Two branch-free loops (beat, then no-beat positions) so the compiler can vectorise the shift.
            lb = log_beat[t]
            lnb = log_nobeat[t]
            for p in range(1, beat_states):
                new[base + p] = delta[base + p - 1] + lb
            for p in range(max(1, beat_states), tau):
                new[base + p] = delta[base + p - 1] + lnb
        delta, new = new, delta
    # Backtrack: the state at the last frame, then walk back position by position.
    best = -1e300
    state = 0
    for s in range(n_states):
        if delta[s] > best:
            best = delta[s]
            state = s
    j = 0
    for k in range(n_p):
        if first[k] <= state < first[k + 1]:
            j = k
    pos = state - first[j]
    beats = np.zeros(n_frames, dtype=np.int64)
    count = 0
    for t in range(n_frames - 1, -1, -1):
        if pos == 0:
            beats[count] = t
            count += 1
            j = back_period[t, j]
            pos = periods[j] - 1
        else:
            pos -= 1
    return beats[:count][::-1].copy()


def _transitions(periods: F64) -> F64:
    ratio = periods[None, :] / periods[:, None]
    log_t = -TRANSITION_LAMBDA * np.abs(ratio - 1.0)
    log_t -= np.log(np.exp(log_t).sum(axis=1, keepdims=True))
    return np.asarray(log_t, dtype=np.float64)


def decode_beats(activation: F64, period: float) -> I64:
    """Beat frames of the most likely path through periods around the global one."""
    lo = max(int(np.floor(period * RANGE[0])), 4)
    hi = max(int(np.ceil(period * RANGE[1])), lo + 1)
    periods = np.arange(lo, hi + 1, dtype=np.int64)
    a = np.clip(activation, 1e-4, 1 - 1e-4)
    log_beat = np.log(a)
    log_nobeat = np.log((1.0 - a) / (OBS_LAMBDA - 1))
    reach = max(1, int(np.ceil(MAX_CHANGE * hi)))
    log_trans = _transitions(periods.astype(np.float64))
    return _viterbi(log_beat, log_nobeat, periods, log_trans, OBS_LAMBDA, reach)


def refine(activation: F64, frames: I64) -> F64:
    """Each beat moved to the local activation peak within ±30 ms, with sub-frame parabolic interpolation."""
    out = np.empty(len(frames))
    radius = 3
    for k, f in enumerate(frames):
        lo, hi = max(0, f - radius), min(len(activation), f + radius + 1)
        seg = activation[lo:hi]
        m = lo + int(np.argmax(seg)) if seg.max(initial=0.0) > 0 else int(f)
        shift = 0.0
        if 0 < m < len(activation) - 1:
            a, b, c = activation[m - 1], activation[m], activation[m + 1]
            denom = a - 2 * b + c
            if denom < 0:
                shift = 0.5 * (a - c) / denom
        out[k] = m + shift
    return out


def _spaced(times: F64, min_gap_s: float) -> npt.NDArray[np.bool_]:
    """Which beats to keep so that every kept beat is at least min_gap_s after the one kept before it (a
    refined beat can land on its neighbour's peak)."""
    keep = np.zeros(len(times), dtype=np.bool_)
    last = -np.inf
    for i, t in enumerate(times):
        if t >= 0 and t - last >= min_gap_s:
            keep[i] = True
            last = t
    return keep


def track_beats(
    feats: RhythmFeatures, calibration_s: float = CALIBRATION_S, prior_octaves: float = PRIOR_OCTAVES
) -> BeatTrack:
    """Tempo and beats of one track; calibration_s is the activation's systematic lead or lag [s], and
    prior_octaves the spread of the tempo prior (the network's activation already marks the notated beat,
    so it needs almost none)."""
    act = smooth(np.clip(feats.activation, 0.0, 1.0))
    if feats.n_frames < 4 * FPS or float(act.max(initial=0.0)) <= 0:
        return BeatTrack(0.0, np.zeros(0), np.zeros(0), 0.0)
    windows = windowed_acf(act)
    acf = windows.mean()
    period, clarity = period_from_acf(acf, prior_octaves)
    frames = decode_beats(act, period)
    times = refine(act, frames) / FPS - calibration_s
    keep = _spaced(times, 0.5 * period / FPS)
    times, frames = times[keep], frames[keep]
    ibi = np.diff(times)
    tempo = 60.0 / float(np.median(ibi)) if len(ibi) else 60.0 * FPS / period
    return BeatTrack(tempo, times, act[frames], clarity, periodicity(acf, 60.0 * FPS / tempo), windows)


def smooth(x: F64, width: int = 3) -> F64:
    if len(x) < width:
        return x
    kernel = np.hanning(width + 2)[1:-1]
    return np.asarray(np.convolve(x, kernel / kernel.sum(), mode="same"), dtype=np.float64)
