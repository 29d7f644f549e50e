"""Decode an audio file at its native rate and check it is something a show can be built on."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt
import soundfile as sf

MAX_DURATION_S = 30 * 60.0
SILENCE_PEAK = 10 ** (-60 / 20)
"""Below −60 dBFS peak a track is silent: nothing to analyse."""


class AudioRejectedError(ValueError):
    """The file is not usable audio. `reason` is a short machine-readable slug."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(detail)
        self.reason = reason


def reason_of(exc: Exception) -> str:
    """What libsndfile said, without the file's path: the path is the server's temporary file, which is
    no business of the client's (and tells an attacker the service's layout)."""
    said = getattr(exc, "error_string", None)
    return str(said) if said else "the decoder could not read it"


@dataclass(frozen=True)
class Decoded:
    samples: npt.NDArray[np.float32]
    """Shape (channels, frames), float32 in [−1, 1]."""
    sample_rate_hz: int
    """[Hz]"""
    format: str

    @property
    def duration_s(self) -> float:
        return float(self.samples.shape[1]) / self.sample_rate_hz

    @property
    def channels(self) -> int:
        return int(self.samples.shape[0])


CHUNKED: dict[tuple[bytes, bytes], tuple[bytes, Literal["little", "big"]]] = {
    (b"RIFF", b"WAVE"): (b"data", "little"),
    (b"FORM", b"AIFF"): (b"SSND", "big"),
    (b"FORM", b"AIFC"): (b"SSND", "big"),
}
"""Chunked containers (RIFF/WAVE and IFF/AIFF, AIFF-C): the chunk that holds the samples, and the byte order
of the chunk sizes."""


def _chunks_truncated(path: Path) -> bool:
    """True when a WAV or AIFF file's sample chunk (`data`, `SSND`) declares more bytes than the file holds.

    libsndfile counts frames from what is present, so a cut-off upload would otherwise pass as shorter audio.
    """
    with path.open("rb") as fh:
        head = fh.read(1 << 16)
    layout = CHUNKED.get((head[:4], head[8:12]))
    if layout is None:
        return False
    samples, order = layout
    pos = 12
    while pos + 8 <= len(head):
        chunk, size = head[pos : pos + 4], int.from_bytes(head[pos + 4 : pos + 8], order)
        if chunk == samples:
            return pos + 8 + size > path.stat().st_size
        pos += 8 + size + (size & 1)
    return False


def probe(path: Path, max_duration_s: float = MAX_DURATION_S) -> sf._SoundFileInfo:
    """Header check without decoding: refuses non-audio, empty and over-long files."""
    if path.stat().st_size == 0:
        raise AudioRejectedError("empty", "the file is empty")
    try:
        info = sf.info(str(path))
    except (sf.LibsndfileError, RuntimeError, TypeError) as exc:
        detail = f"not a readable wav, flac, aiff, caf, ogg, mp3 or m4a file: {reason_of(exc)}"
        raise AudioRejectedError("not-audio", detail) from exc
    if info.frames <= 0 or info.samplerate <= 0:
        raise AudioRejectedError("empty", "the file holds no audio frames")
    if info.format in ("WAV", "WAVEX", "AIFF") and _chunks_truncated(path):
        raise AudioRejectedError(
            "truncated", "the file is cut short: its header promises more audio than it holds"
        )
    if info.duration > max_duration_s:
        raise AudioRejectedError(
            "too-long", f"{info.duration / 60:.1f} min is over the {max_duration_s / 60:.0f} min limit"
        )
    return info


def decode(path: Path, max_duration_s: float = MAX_DURATION_S) -> Decoded:
    """Decode the whole file; refuses truncated and silent audio as well as what `probe` refuses."""
    info = probe(path, max_duration_s)
    try:
        data, sr = sf.read(str(path), dtype="float32", always_2d=True)
    except (sf.LibsndfileError, RuntimeError) as exc:
        detail = f"the audio data is damaged or cut short: {reason_of(exc)}"
        raise AudioRejectedError("truncated", detail) from exc
    # MP3 frame counts in the header are estimates; lossless formats must deliver every declared frame.
    if info.format in ("WAV", "FLAC", "WAVEX", "AIFF") and len(data) < info.frames:
        raise AudioRejectedError("truncated", f"the file declares {info.frames} frames but holds {len(data)}")
    if len(data) == 0:
        raise AudioRejectedError("empty", "the file holds no audio frames")
    samples = np.ascontiguousarray(data.T)
    if not np.all(np.isfinite(samples)):
        raise AudioRejectedError("not-audio", "the audio holds non-finite samples")
    if float(np.max(np.abs(samples))) < SILENCE_PEAK:
        raise AudioRejectedError("silent", "the track is silent (peak below −60 dBFS)")
    return Decoded(samples, int(sr), info.format)
