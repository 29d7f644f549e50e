"""The music as the .skyc format wants it: MPEG audio (the loader accepts ``audio/mpeg`` only).

An MP3 goes in as it is; anything else is encoded by the ffmpeg imageio-ffmpeg ships (LAME, VBR quality 2),
so no system codec is needed.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

from wow_kit.confined import run_confined

MP3_MAGIC = (b"ID3", b"\xff\xfb", b"\xff\xf3", b"\xff\xf2")
MAX_AUDIO_BYTES = 200 * 1024 * 1024
"""The largest music file taken in [bytes]."""
ENCODE_TIMEOUT_S = 600


class AudioAssetError(ValueError):
    """Music that cannot be turned into MP3, with the reason."""


def mp3_of(path: Path) -> bytes:
    """The file's audio as MP3 bytes."""
    if not path.is_file():
        raise AudioAssetError(f"{path}: no such file")
    if path.stat().st_size > MAX_AUDIO_BYTES:
        raise AudioAssetError(f"{path}: larger than {MAX_AUDIO_BYTES // 2**20} MiB")
    try:
        return mp3_from_bytes(path.read_bytes())
    except AudioAssetError as exc:
        raise AudioAssetError(f"{path}: {exc}") from exc


def mp3_from_bytes(raw: bytes) -> bytes:
    """Audio bytes (any format ffmpeg reads from a stream) as MP3 bytes."""
    if len(raw) > MAX_AUDIO_BYTES:
        raise AudioAssetError(f"larger than {MAX_AUDIO_BYTES // 2**20} MiB")
    if raw.startswith(MP3_MAGIC):
        return raw
    import imageio_ffmpeg

    # Only the pipe: a playlist or concat list read from it cannot make ffmpeg open a file or a URL.
    cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-nostdin", "-hide_banner", "-loglevel", "error"]
    cmd += ["-protocol_whitelist", "pipe", "-i", "pipe:0"]
    cmd += ["-vn", "-codec:a", "libmp3lame", "-q:a", "2", "-f", "mp3", "pipe:1"]
    try:
        done = run_confined(cmd, ENCODE_TIMEOUT_S, stdin=raw)
    except subprocess.TimeoutExpired as exc:
        raise AudioAssetError(f"encoding took over {ENCODE_TIMEOUT_S} s") from exc
    if done.returncode != 0 or not done.stdout:
        why = done.stderr.decode(errors="replace").strip().splitlines()[-1:] or ["no audio"]
        raise AudioAssetError(f"cannot encode as MP3: {why[0]}")
    return done.stdout
