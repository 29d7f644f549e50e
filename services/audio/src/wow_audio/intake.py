"""Check an uploaded file is usable audio before it is stored: header, full decode, silence."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import soundfile as sf

from wow_audio.analysis.decode import SILENCE_PEAK, AudioRejectedError, probe

EXTENSION = {"WAV": ".wav", "WAVEX": ".wav", "FLAC": ".flac", "OGG": ".ogg", "MP3": ".mp3"}


@dataclass(frozen=True)
class Checked:
    format: str
    sample_rate_hz: int
    channels: int
    duration_s: float

    @property
    def extension(self) -> str:
        return EXTENSION.get(self.format, ".audio")


def check_file(path: Path, max_duration_s: float) -> Checked:
    """Decode the whole file block by block (so nothing large is held) and refuse what a show cannot use."""
    info = probe(path, max_duration_s)
    if info.format not in EXTENSION:
        raise AudioRejectedError(
            "not-audio", f"{info.format} files are not accepted; send wav, flac, ogg or mp3"
        )
    peak, frames = 0.0, 0
    try:
        with sf.SoundFile(str(path)) as fh:
            for block in fh.blocks(blocksize=1 << 18, dtype="float32", always_2d=True):
                frames += len(block)
                if not np.all(np.isfinite(block)):
                    raise AudioRejectedError("not-audio", "the audio holds non-finite samples")
                peak = max(peak, float(np.max(np.abs(block), initial=0.0)))
    except (sf.LibsndfileError, RuntimeError) as exc:
        raise AudioRejectedError("truncated", f"the audio data is damaged or cut short: {exc}") from exc
    if frames == 0:
        raise AudioRejectedError("empty", "the file holds no audio frames")
    if peak < SILENCE_PEAK:
        raise AudioRejectedError("silent", "the track is silent (peak below −60 dBFS)")
    return Checked(info.format, int(info.samplerate), int(info.channels), frames / info.samplerate)
