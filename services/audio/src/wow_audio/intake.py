"""Check an uploaded file is usable audio before it is stored: header, full decode, silence."""

from __future__ import annotations

import hashlib
import os
import subprocess
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import numpy.typing as npt
import soundfile as sf
from wow_kit.confined import run_confined

from wow_audio.analysis.decode import SILENCE_PEAK, AudioRejectedError, probe, reason_of

EXTENSION = {"WAV": ".wav", "WAVEX": ".wav", "FLAC": ".flac", "OGG": ".ogg", "MP3": ".mp3"}
KEPT_AS_FLAC = {"AIFF", "CAF", "W64", "RF64"}
"""Masters a DAW bounces that no browser plays (Logic and GarageBand write AIFF and CAF; Wave64 and RF64
are WAV past 4 GB): decoded by libsndfile, checked like any upload, and kept as lossless FLAC, which the
Studio's player and every tool here read."""
ACCEPTED = "wav, flac, aiff, caf, ogg, mp3 or m4a"
MP4_BRANDS = (b"M4A ", b"M4B ", b"mp41", b"mp42", b"isom", b"iso2", b"dash")
"""ISO base media (MPEG-4) brands an AAC or ALAC file is written with: what GarageBand, iTunes and Apple
Music write. libsndfile reads none of them; ffmpeg's mov demuxer does."""
FFMPEG_TIMEOUT_S = 300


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
    return _checked(path, _probed(path, max_duration_s), None)


Sink = Callable[[npt.NDArray[np.generic]], None]
"""Takes each decoded block, as it is checked (the FLAC re-encode writes it)."""


def _probed(path: Path, max_duration_s: float) -> sf._SoundFileInfo:
    info = probe(path, max_duration_s)
    if info.format not in EXTENSION and info.format not in KEPT_AS_FLAC:
        raise AudioRejectedError("not-audio", f"{info.format} files are not accepted; send {ACCEPTED}")
    return info


def _checked(path: Path, info: sf._SoundFileInfo, sink: Sink | None) -> Checked:
    """The check's one decode. With a sink, integer PCM is read as int32, which the sink gets unscaled
    (see as_flac), and its peak is taken in full-scale units; otherwise, float32."""
    peak, frames = 0.0, 0
    try:
        with sf.SoundFile(str(path)) as fh:
            integer = sink is not None and fh.subtype.startswith("PCM_")
            dtype = "int32" if integer else "float32"
            for block in fh.blocks(blocksize=1 << 18, dtype=dtype, always_2d=True):
                frames += len(block)
                peak = max(peak, _block_peak(block, integer))
                if sink is not None:
                    sink(block)
    except (sf.LibsndfileError, RuntimeError) as exc:
        detail = f"the audio data is damaged or cut short: {reason_of(exc)}"
        raise AudioRejectedError("truncated", detail) from exc
    if frames == 0:
        raise AudioRejectedError("empty", "the file holds no audio frames")
    _refuse_cut_short(path, info.format, frames, int(info.frames), float(info.samplerate))
    if peak < SILENCE_PEAK:
        raise AudioRejectedError("silent", "the track is silent (peak below −60 dBFS)")
    return Checked(info.format, int(info.samplerate), int(info.channels), frames / info.samplerate)


def _block_peak(block: npt.NDArray[np.generic], integer: bool) -> float:
    """Peak of one block [1; full scale]. Float samples must be finite."""
    if integer:
        return float(np.max(np.abs(block.astype(np.int64)), initial=0)) / 2.0**31
    if not np.all(np.isfinite(block)):
        raise AudioRejectedError("not-audio", "the audio holds non-finite samples")
    return float(np.max(np.abs(block), initial=0.0))


CUT_SHORT_TOLERANCE = 0.001
"""Decoded frames may fall this fraction short of the header's count (codec padding) [1]."""
OGG_TAIL_BYTES = 1 << 16
"""How much of an Ogg file's end holds its last page header (a page is at most ~64 kB) [B]."""


def _refuse_cut_short(path: Path, fmt: str, decoded: int, declared: int, rate_hz: float) -> None:
    """A file whose decode ends before its own header says, or an Ogg stream with no end-of-stream page,
    was cut short (an interrupted copy or upload): refused, saying how much of it was decodable."""
    have = f"{decoded / rate_hz:.1f} s decodable"
    if declared > 0 and decoded < declared * (1.0 - CUT_SHORT_TOLERANCE):
        raise AudioRejectedError(
            "truncated", f"the file is cut short: {have} of the {declared / rate_hz:.1f} s it declares"
        )
    if fmt == "OGG" and not ogg_has_end_of_stream(path):
        raise AudioRejectedError(
            "truncated", f"the Ogg stream has no end-of-stream page (cut short?); {have}"
        )


def ogg_has_end_of_stream(path: Path) -> bool:
    """Whether the file's last Ogg page carries the end-of-stream flag (RFC 3533, header_type bit 0x04)."""
    with path.open("rb") as fh:
        fh.seek(0, 2)
        size = fh.tell()
        fh.seek(max(0, size - OGG_TAIL_BYTES))
        tail = fh.read()
    at = tail.rfind(b"OggS")
    # capture pattern (4), version (1), header_type (1): a complete final page has EOS set.
    return at >= 0 and at + 5 < len(tail) and tail[at + 4] == 0 and bool(tail[at + 5] & 0x04)


@dataclass(frozen=True)
class Kept:
    """The file the store keeps for an upload: its path, sha256 and size, and how it was checked."""

    path: Path
    sha256: str | None
    """None when the file is the one sent: its hash was taken as it arrived."""
    size_bytes: int
    checked: Checked


def as_flac(path: Path, info: sf._SoundFileInfo) -> Kept:
    """The upload at path checked and re-encoded as FLAC beside it in the same decode (the original
    removed; nothing kept if the check refuses it): 16-bit sources stay 16-bit, deeper ones become 24-bit,
    FLAC's deepest.

    Integer samples go through as int32, which libsndfile shifts exactly (through float it scales by
    2^15 one way and 2^15 − 1 the other, so no sample would come back the same); float ones are clipped
    to full scale first."""
    out = path.with_suffix(".flac.part")
    subtype = "PCM_16" if info.subtype in ("PCM_S8", "PCM_U8", "PCM_16") else "PCM_24"
    integer = info.subtype.startswith("PCM_")
    try:
        with sf.SoundFile(
            str(out), "w", samplerate=info.samplerate, channels=info.channels, format="FLAC", subtype=subtype
        ) as dst:

            def write(block: npt.NDArray[np.generic]) -> None:
                try:
                    dst.write(block if integer else np.clip(block, -1.0, 1.0))
                except sf.LibsndfileError as exc:  # our disk, not the upload: not to be read as damage
                    raise OSError(f"writing the FLAC failed: {reason_of(exc)}") from exc

            checked = _checked(path, info, write)
    except BaseException:
        out.unlink(missing_ok=True)
        raise
    digest, size = _digest(out)
    os.replace(out, path)
    return Kept(path, digest, size, replace(checked, format="FLAC"))


def _digest(path: Path) -> tuple[str, int]:
    h, size = hashlib.sha256(), 0
    with path.open("rb") as fh:
        while chunk := fh.read(1 << 20):
            h.update(chunk)
            size += len(chunk)
    return h.hexdigest(), size


def is_mp4(path: Path) -> bool:
    with path.open("rb") as fh:
        head = fh.read(12)
    return head[4:8] == b"ftyp" and head[8:12] in MP4_BRANDS


def flac_from_mp4(path: Path, max_duration_s: float) -> None:
    """Replace an MPEG-4 audio file at path by its first audio stream as FLAC (16-bit: what AAC carries).

    ffmpeg decodes hostile bytes here, so it gets only what it needs: the mov demuxer named (no format
    probing), the file protocol, no stdin, one audio stream, a duration cap one second past the limit (a
    small file can hold hours of low-rate audio) and a timeout. ffmpeg applies the file's edit list, so
    the AAC encoder's priming samples are cut and the beats keep their time."""
    import imageio_ffmpeg

    out = path.with_suffix(".m4a.flac")
    cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-nostdin", "-hide_banner", "-loglevel", "error"]
    cmd += ["-protocol_whitelist", "file", "-f", "mov", "-i", str(path), "-map", "0:a:0", "-vn", "-sn", "-dn"]
    cmd += ["-t", f"{max_duration_s + 1:.0f}", "-c:a", "flac", "-sample_fmt", "s16"]
    cmd += ["-f", "flac", "-y", str(out)]
    try:
        ran = run_confined(cmd, FFMPEG_TIMEOUT_S)
    except subprocess.TimeoutExpired as exc:
        out.unlink(missing_ok=True)
        raise AudioRejectedError("not-audio", f"the m4a took over {FFMPEG_TIMEOUT_S} s to decode") from exc
    if ran.returncode != 0 or not out.exists() or out.stat().st_size == 0:
        out.unlink(missing_ok=True)
        said = ran.stderr.decode(errors="replace").strip().splitlines()
        why = said[-1].rsplit(": ", 1)[-1] if said else "no audio stream"
        raise AudioRejectedError("not-audio", f"not a readable m4a file: {why}")
    os.replace(out, path)


def kept_file(path: Path, max_duration_s: float) -> Kept:
    """What the store keeps for the upload at path, checked: the file as sent, or re-encoded as FLAC in its
    place when no browser or libsndfile reads it (AIFF, CAF, MPEG-4 audio)."""
    decoded = is_mp4(path)
    if decoded:
        flac_from_mp4(path, max_duration_s)
    info = _probed(path, max_duration_s)
    if info.format in KEPT_AS_FLAC:
        return as_flac(path, info)
    checked = _checked(path, info, None)
    if decoded:
        digest, size = _digest(path)
        return Kept(path, digest, size, checked)
    return Kept(path, None, path.stat().st_size, checked)
