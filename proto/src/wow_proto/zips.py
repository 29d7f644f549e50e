"""Reading zips that came from a client (.skyc shows, project bundles): every failure is a `ZipReadError`.

Python's zipfile raises a different exception for each way a file can be damaged or foreign: BadZipFile
for a bad CRC or header, zlib.error for a broken deflate stream, EOFError for a cut one, RuntimeError for an
encrypted member, NotImplementedError for a compression method or zip version it lacks. A reader of hostile
bytes must refuse them all, with the member's name.
"""

from __future__ import annotations

import io
import zipfile
import zlib

READ_ERRORS = (zipfile.BadZipFile, zlib.error, EOFError, RuntimeError, NotImplementedError, ValueError)


class ZipReadError(ValueError):
    """The zip, or one of its members, cannot be read."""


def open_zip(raw: bytes, max_unpacked_bytes: int | None = None) -> zipfile.ZipFile:
    """The zip's directory, or why there is none. With max_unpacked_bytes, a zip whose members declare more
    than that in all is refused before anything is unpacked (zipfile reads no member past its declared
    size, so the declaration bounds a zip bomb)."""
    try:
        z = zipfile.ZipFile(io.BytesIO(raw))
    except READ_ERRORS as exc:
        raise ZipReadError(f"not a ZIP: {exc}") from exc
    total = sum(i.file_size for i in z.infolist())
    if max_unpacked_bytes is not None and total > max_unpacked_bytes:
        z.close()
        raise ZipReadError(
            f"it unpacks to {total // 2**20} MiB; at most {max_unpacked_bytes // 2**20} MiB is read"
        )
    return z


def read_member(z: zipfile.ZipFile, name: str) -> bytes:
    """A member's bytes (KeyError when there is no such member), or why they cannot be had."""
    try:
        return z.read(name)
    except KeyError:
        raise
    except READ_ERRORS as exc:
        raise ZipReadError(f"{name} cannot be read from the zip: {exc}") from exc
