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
    (b"RF64", b"WAVE"): (b"data", "little"),
    (b"BW64", b"WAVE"): (b"data", "little"),
    (b"FORM", b"AIFF"): (b"SSND", "big"),
    (b"FORM", b"AIFC"): (b"SSND", "big"),
}
"""Chunked containers (RIFF/WAVE and its 64-bit forms RF64 and BW64, IFF/AIFF, AIFF-C): the chunk that holds
the samples, and the byte order of the chunk sizes."""
NO_SIZE = 0xFFFFFFFF
"""An RF64 chunk size that says "see the ds64 chunk" (EBU Tech 3306)."""
W64_GUID_TAIL = bytes.fromhex("f3acd3118cd100c04f8edb8a")
"""The last 12 bytes of Sony Wave64's chunk GUIDs ("wave", "fmt ", "data", …); its "riff" GUID differs."""
W64_RIFF = b"riff" + bytes.fromhex("2e91cf11a5d628db04c10000")


def _chunks_truncated(path: Path) -> bool:
    """True when a WAV, RF64, Wave64 or AIFF file's sample chunk declares more bytes than the file holds.

    libsndfile counts frames from what is present, so a cut-off upload would otherwise pass as shorter audio.
    """
    with path.open("rb") as fh:
        head = fh.read(1 << 16)
    end = _w64_data_end(head) if head[:16] == W64_RIFF else _riff_data_end(head)
    return end is not None and end > path.stat().st_size


def _riff_data_end(head: bytes) -> int | None:
    """Where a RIFF-style file's sample chunk says its data ends [B]; None where that is not in `head`."""
    layout = CHUNKED.get((head[:4], head[8:12]))
    if layout is None:
        return None
    samples, order = layout
    ds64_data: int | None = None
    pos = 12
    while pos + 8 <= len(head):
        chunk, size = head[pos : pos + 4], int.from_bytes(head[pos + 4 : pos + 8], order)
        if chunk == b"ds64" and pos + 32 <= len(head):
            ds64_data = int.from_bytes(head[pos + 16 : pos + 24], "little")
        if chunk == samples:
            if size == NO_SIZE and ds64_data is not None:
                size = ds64_data
            return pos + 8 + size
        pos += 8 + size + (size & 1)
    return None


def _w64_data_end(head: bytes) -> int | None:
    """Where a Wave64 file's data chunk says its data ends [B]: chunks are a 16-byte GUID and a 64-bit
    size that counts their own 24-byte header, each starting on an 8-byte boundary."""
    pos = 40
    while pos + 24 <= len(head):
        guid, size = head[pos : pos + 16], int.from_bytes(head[pos + 16 : pos + 24], "little")
        if guid == b"data" + W64_GUID_TAIL:
            return pos + size
        if size < 24:
            return None
        pos += (size + 7) & ~7
    return None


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
    if info.format in ("WAV", "WAVEX", "AIFF", "RF64", "W64") and _chunks_truncated(path):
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
