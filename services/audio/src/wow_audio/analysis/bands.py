"""Band-limited energy envelopes from the STFT magnitude, and their peaks."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.signal import find_peaks
from wow_proto.clips import BANDS_HZ

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]


class BandError(ValueError):
    """The band is unknown, inverted, or lies outside what the recording contains."""


def band_range(
    name: str | None, lo_hz: float | None, hi_hz: float | None, nyquist_hz: float
) -> tuple[float, float]:
    if name is not None and name != "custom":
        if name not in BANDS_HZ:
            raise BandError(f"unknown band {name!r}; known: {', '.join(BANDS_HZ)} or custom with lo and hi")
        return BANDS_HZ[name]
    if lo_hz is None or hi_hz is None:
        raise BandError("a custom band needs lo and hi [Hz]")
    if not (0 <= lo_hz < hi_hz):
        raise BandError(f"band [{lo_hz}, {hi_hz}] Hz must have 0 ≤ lo < hi")
    if lo_hz >= nyquist_hz:
        raise BandError(f"band starts at {lo_hz} Hz, above the recording's Nyquist frequency {nyquist_hz} Hz")
    return lo_hz, hi_hz


def band_envelope(magnitude: F32, freqs_hz: F64, lo_hz: float, hi_hz: float) -> F32:
    """Sum of STFT magnitude bins in [lo, hi), normalised to unit peak (zeros if the band is empty)."""
    mask = (freqs_hz >= lo_hz) & (freqs_hz < hi_hz)
    env = magnitude[mask].sum(axis=0, dtype=np.float64) if mask.any() else np.zeros(magnitude.shape[1])
    peak = float(env.max(initial=0.0))
    return (env / peak if peak > 0 else env).astype(np.float32)


@dataclass(frozen=True)
class PeakQuery:
    height: float | None = None
    """Minimum height [1; envelope is unit-peak]."""
    distance_s: float | None = None
    """Minimum spacing between peaks [s]."""
    prominence: float | None = None
    """Minimum prominence [1]."""


def band_peaks(envelope: F32, frame_rate_hz: float, q: PeakQuery) -> tuple[F64, F64]:
    """Peak times [s] and heights, with scipy.signal.find_peaks semantics."""
    distance = None if q.distance_s is None else max(1, round(q.distance_s * frame_rate_hz))
    idx, _props = find_peaks(envelope, height=q.height, distance=distance, prominence=q.prominence)
    return idx / frame_rate_hz, envelope[idx].astype(np.float64)
