"""Bundle import, pure: what a hostile or damaged zip gets is a BundleError with the reason, never more."""

from __future__ import annotations

import io
import zipfile
from datetime import UTC, datetime

import pytest
from wow_proto.examples import project as example_project
from wow_proto.store import BundleManifest
from wow_showstore.bundle import MAX_UNPACKED_BYTES, Bundle, BundleError, pack, unpack


def _bundle() -> bytes:
    doc = example_project()
    manifest = BundleManifest(
        project_id=doc.id,
        project_revision=1,
        audio_id=None,
        shows=[],
        exported_at=datetime(2026, 12, 24, tzinfo=UTC),
    )
    return pack(Bundle(manifest, doc, None, {}))


def test_a_packed_bundle_unpacks_to_the_same_project() -> None:
    assert unpack(_bundle()).project == example_project()


def test_a_zip_bomb_is_refused_before_it_is_unpacked() -> None:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        with zipfile.ZipFile(io.BytesIO(_bundle())) as src:
            for item in src.infolist():
                z.writestr(item.filename, src.read(item))
        with z.open("padding", "w", force_zip64=True) as fh:  # half a GiB of zeros: a few hundred KiB zipped
            zeros = bytes(1 << 20)
            for _ in range(MAX_UNPACKED_BYTES // len(zeros) + 1):
                fh.write(zeros)
    assert len(buf.getvalue()) < 4 * 2**20
    with pytest.raises(BundleError, match=r"unpacks to 51[2-3] MiB"):
        unpack(buf.getvalue())


def test_a_damaged_member_is_refused_with_its_name() -> None:
    raw = bytearray(_bundle())
    info = zipfile.ZipFile(io.BytesIO(bytes(raw))).getinfo("project.json")
    body = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    raw[body + info.compress_size // 2] ^= 0xFF  # inside the deflated project.json
    with pytest.raises(BundleError, match=r"project\.json cannot be read"):
        unpack(bytes(raw))
