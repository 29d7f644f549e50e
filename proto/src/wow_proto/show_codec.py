"""Show file encoding: arrays ↔ PackedArray, content hash, gzip container."""

from __future__ import annotations

import gzip
import hashlib
import zlib
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from wow_proto.show import PackedArray, ShowFile, ShowHeader, VesselTrack

MAX_SHOW_BYTES = 64 * 1024 * 1024
"""Refuse to inflate anything larger [bytes]: a show is a few MB, a bomb is not."""


class ShowIntegrityError(ValueError):
    """The file is not a show, is corrupt, or its content hash does not match."""


def pack(values: npt.ArrayLike, dtype: str) -> PackedArray:
    arr = np.ascontiguousarray(np.asarray(values), dtype=np.dtype(dtype))
    return PackedArray(dtype=dtype, shape=list(arr.shape), data=arr.tobytes())


def unpack(arr: PackedArray) -> npt.NDArray[np.generic]:
    return np.frombuffer(arr.data, dtype=np.dtype(arr.dtype)).reshape(arr.shape)


@dataclass(frozen=True, slots=True)
class VesselArrays:
    """One vessel's samples as numpy arrays, before packing."""

    vessel_id: str
    x_m: npt.NDArray[np.floating]
    y_m: npt.NDArray[np.floating]
    heading_rad: npt.NDArray[np.floating]
    vx_mps: npt.NDArray[np.floating]
    vy_mps: npt.NDArray[np.floating]
    yaw_rate_radps: npt.NDArray[np.floating]
    lights_rgbi: npt.NDArray[np.uint8]
    jet_height_m: npt.NDArray[np.floating]
    jet_on: npt.NDArray[np.bool_]

    def to_track(self) -> VesselTrack:
        return VesselTrack(
            vessel_id=self.vessel_id,
            x_m=pack(self.x_m, "<f4"),
            y_m=pack(self.y_m, "<f4"),
            heading_rad=pack(self.heading_rad, "<f4"),
            vx_mps=pack(self.vx_mps, "<f4"),
            vy_mps=pack(self.vy_mps, "<f4"),
            yaw_rate_radps=pack(self.yaw_rate_radps, "<f4"),
            lights_rgbi=pack(self.lights_rgbi, "<u1"),
            jet_height_m=pack(np.clip(self.jet_height_m, 0.0, 6.0), "<f4"),
            jet_on=pack(self.jet_on.astype(np.uint8), "<u1"),
        )


def content_hash(show: ShowFile) -> str:
    """sha256 over the canonical JSON with header.content_hash empty."""
    blank = show.model_copy(update={"header": show.header.model_copy(update={"content_hash": ""})})
    return hashlib.sha256(blank.to_json_bytes()).hexdigest()


def build_show(header: ShowHeader, vessels: list[VesselArrays]) -> ShowFile:
    """Assemble a show from arrays and stamp its content hash."""
    show = ShowFile(
        header=header.model_copy(update={"content_hash": ""}), vessels=[v.to_track() for v in vessels]
    )
    stamped = show.header.model_copy(update={"content_hash": content_hash(show)})
    return show.model_copy(update={"header": stamped})


def encode_show(show: ShowFile) -> bytes:
    """The on-disk form: deterministic gzip (mtime 0) of the canonical JSON."""
    if not show.header.content_hash:
        raise ShowIntegrityError("refusing to encode a show without a content hash")
    return gzip.compress(show.to_json_bytes(), compresslevel=6, mtime=0)


GZIP_HEAD = bytes.fromhex("1f8b08000000000000")
"""What encode_show's gzip header starts with: magic, deflate, no flags (no name, comment or extra field),
mtime 0, XFL 0 (level 6). Then one OS byte: 3 (Unix) or 255 (unknown), by Python version."""
GZIP_OS = frozenset({0x03, 0xFF})


def _canonical_container(raw: bytes) -> bool:
    """A show file is exactly what encode_show writes around its JSON: a header with anything else in it
    (a timestamp, a name, flags) is not one of ours, even where the JSON inside is intact."""
    return raw[: len(GZIP_HEAD)] == GZIP_HEAD and len(raw) > len(GZIP_HEAD) and raw[len(GZIP_HEAD)] in GZIP_OS


def decode_show(raw: bytes, *, verify: bool = True) -> ShowFile:
    """Parse a show file; raise ShowIntegrityError when it is corrupt or its hash does not match."""
    if verify and not _canonical_container(raw):
        raise ShowIntegrityError("not a show file: its gzip header is not the canonical one")
    inflater = zlib.decompressobj(wbits=31)  # 31: gzip container (CRC-32 and length checked at the end)
    try:
        body = inflater.decompress(raw, MAX_SHOW_BYTES + 1)
    except zlib.error as exc:
        raise ShowIntegrityError(f"not a gzip show file: {exc}") from exc
    if len(body) > MAX_SHOW_BYTES:
        raise ShowIntegrityError("show file inflates beyond the size limit")
    if not inflater.eof:
        raise ShowIntegrityError("truncated show file")
    if inflater.unused_data:
        raise ShowIntegrityError("bytes after the end of the show file")
    try:
        show = ShowFile.model_validate_json(body)
    except ValueError as exc:
        raise ShowIntegrityError(f"malformed show file: {exc}") from exc
    if verify and content_hash(show) != show.header.content_hash:
        raise ShowIntegrityError("content hash mismatch: the show was altered or truncated")
    return show
