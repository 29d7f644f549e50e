"""Receive a multipart upload as a stream: hash and count while writing, stop at the size limit.

A declared Content-Length above the limit is refused before anything is read; a body without one (or
lying) is counted as it arrives and abandoned the moment it crosses the limit, its partial file removed.
Fields beside the file and part headers are bounded too.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import AsyncIterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, cast

from python_multipart.multipart import MultipartParser, parse_options_header

if TYPE_CHECKING:
    from python_multipart.multipart import MultipartCallbacks

ALLOWED_EXTENSIONS = {".wav", ".flac", ".ogg", ".oga", ".mp3"}
FORM_SLACK_BYTES = 64 * 1024
"""What a body may hold beside the file: boundaries, part headers and small fields [B]."""
MAX_HEADER_BYTES = 8 * 1024
"""Largest part header (name or value) [B]."""


class UploadError(ValueError):
    """The request is not an acceptable upload. `status` is the HTTP status to answer with."""

    def __init__(self, status: int, reason: str, detail: str) -> None:
        super().__init__(detail)
        self.status, self.reason = status, reason


@dataclass
class Received:
    path: Path
    sha256: str
    size_bytes: int
    filename: str


@dataclass
class _State:
    fh: object = None
    hasher: hashlib._Hash = field(default_factory=hashlib.sha256)
    size: int = 0
    filename: str | None = None
    in_file: bool = False
    header_field: bytearray = field(default_factory=bytearray)
    header_value: bytearray = field(default_factory=bytearray)
    headers: dict[str, bytes] = field(default_factory=dict)
    files: int = 0
    other_bytes: int = 0


def boundary_of(content_type: str | None) -> bytes:
    if not content_type:
        raise UploadError(400, "not-multipart", "expected multipart/form-data with a `file` part")
    ctype, params = parse_options_header(content_type)
    if ctype != b"multipart/form-data" or b"boundary" not in params:
        raise UploadError(400, "not-multipart", "expected multipart/form-data with a `file` part")
    return params[b"boundary"]


async def receive_upload(
    chunks: AsyncIterator[bytes], content_type: str | None, tmp_dir: Path, max_bytes: int
) -> Received:
    """Stream the `file` part of a multipart body into tmp_dir; raise UploadError (413 over the limit)."""
    boundary = boundary_of(content_type)
    path, st = _open_part(tmp_dir)
    parser = MultipartParser(boundary, cast("MultipartCallbacks", _callbacks(st, max_bytes)))
    try:
        async for chunk in chunks:
            parser.write(chunk)
        parser.finalize()
    except UploadError:
        _discard(st, path)
        raise
    except Exception as exc:  # python-multipart raises several error types on malformed bodies
        _discard(st, path)
        raise UploadError(400, "bad-multipart", f"malformed multipart body: {exc}") from exc
    return _close_part(st, path)


def _open_part(tmp_dir: Path) -> tuple[Path, _State]:
    # Small, local file-system calls: chunk writes of a few tens of kB do not stall the event loop.
    tmp_dir.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=tmp_dir, suffix=".part")
    return Path(name), _State(fh=os.fdopen(fd, "wb"))


def _close_part(st: _State, path: Path) -> Received:
    st.fh.close()  # type: ignore[attr-defined]
    if st.files == 0:
        path.unlink(missing_ok=True)
        raise UploadError(422, "no-file", "the form has no `file` part")
    if st.size == 0:
        path.unlink(missing_ok=True)
        raise UploadError(422, "empty", "the uploaded file is empty")
    return Received(path, st.hasher.hexdigest(), st.size, st.filename or "audio")


def _discard(st: _State, path: Path) -> None:
    try:
        st.fh.close()  # type: ignore[attr-defined]
    finally:
        path.unlink(missing_ok=True)


def _bounded(buf: bytearray, what: str) -> None:
    if len(buf) > MAX_HEADER_BYTES:
        raise UploadError(413, "too-large", f"a {what} is longer than {MAX_HEADER_BYTES} bytes")


def declared_too_large(content_length: str | None, max_bytes: int) -> bool:
    """A declared body that cannot fit the limit (with the form's slack): refused before a byte is read."""
    return bool(
        content_length and content_length.isdigit() and int(content_length) > max_bytes + FORM_SLACK_BYTES
    )


def _callbacks(st: _State, max_bytes: int) -> dict[str, object]:
    def on_part_begin() -> None:
        st.headers.clear()
        st.in_file = False

    def on_header_field(data: bytes, start: int, end: int) -> None:
        st.header_field += data[start:end]
        _bounded(st.header_field, "part header name")

    def on_header_value(data: bytes, start: int, end: int) -> None:
        st.header_value += data[start:end]
        _bounded(st.header_value, "part header value")

    def on_header_end() -> None:
        st.headers[bytes(st.header_field).lower().decode("latin-1")] = bytes(st.header_value)
        st.header_field.clear()
        st.header_value.clear()

    def on_headers_finished() -> None:
        _, params = parse_options_header(st.headers.get("content-disposition", b""))
        if params.get(b"name") == b"file":
            if st.files:
                raise UploadError(422, "many-files", "send exactly one `file` part")
            st.files += 1
            st.in_file = True
            st.filename = Path(params.get(b"filename", b"audio").decode("utf-8", "replace")).name[:255]

    def on_part_data(data: bytes, start: int, end: int) -> None:
        if not st.in_file:
            # Other fields are not kept, but neither are they read without end.
            st.other_bytes += end - start
            if st.other_bytes > FORM_SLACK_BYTES:
                raise UploadError(
                    413, "too-large", f"form fields beside `file` exceed {FORM_SLACK_BYTES} bytes"
                )
            return
        st.size += end - start
        if st.size > max_bytes:
            raise UploadError(
                413, "too-large", f"the upload exceeds the {max_bytes // (1024 * 1024)} MB limit"
            )
        view = data[start:end]
        st.hasher.update(view)
        st.fh.write(view)  # type: ignore[attr-defined]

    return {
        "on_part_begin": on_part_begin,
        "on_header_field": on_header_field,
        "on_header_value": on_header_value,
        "on_header_end": on_header_end,
        "on_headers_finished": on_headers_finished,
        "on_part_data": on_part_data,
    }
