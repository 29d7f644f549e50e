"""Project bundles: one zip with manifest.json, project.json, the master audio and the project's shows.

Export reads only what the store holds. Import checks everything before it writes anything: the manifest,
the project document, each show against its content hash and the audio against its id. A bundle that fails
any check leaves no trace.
"""

from __future__ import annotations

import hashlib
import io
import zipfile
from dataclasses import dataclass
from datetime import datetime

from wow_proto.project import Project
from wow_proto.show_codec import decode_show
from wow_proto.store import BundleManifest
from wow_proto.zips import ZipReadError, open_zip, read_member

MAX_ENTRIES = 1100
MAX_UNPACKED_BYTES = 512 * 1024 * 1024
"""What a bundle may unpack to, summed over its members as its directory declares them (Python's zipfile
reads no member past its declared size): the body limit bounds the zip, this bounds a zip bomb."""


class BundleError(ValueError):
    """The zip is not a bundle this store can import."""


@dataclass(frozen=True)
class Bundle:
    manifest: BundleManifest
    project: Project
    audio: bytes | None
    shows: dict[str, bytes]


def pack(bundle: Bundle) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr("manifest.json", bundle.manifest.model_dump_json(indent=2))
        z.writestr("project.json", bundle.project.model_dump_json(indent=2))
        if bundle.audio is not None and bundle.manifest.audio_id:
            z.writestr(f"audio/{bundle.manifest.audio_id}", bundle.audio, compress_type=zipfile.ZIP_STORED)
        for digest, raw in bundle.shows.items():
            z.writestr(f"shows/{digest}.wowshow", raw, compress_type=zipfile.ZIP_STORED)
    return buf.getvalue()


def unpack(raw: bytes) -> Bundle:
    try:
        z = open_zip(raw, MAX_UNPACKED_BYTES)
    except ZipReadError as exc:
        raise BundleError(str(exc)) from exc
    with z:
        names = set(z.namelist())
        if len(names) > MAX_ENTRIES:
            raise BundleError(f"{len(names)} entries; a bundle has at most {MAX_ENTRIES}")
        for required in ("manifest.json", "project.json"):
            if required not in names:
                raise BundleError(f"missing {required}")
        try:
            manifest = BundleManifest.model_validate_json(_read(z, "manifest.json"))
            project = Project.model_validate_json(_read(z, "project.json"))
        except ValueError as exc:
            raise BundleError(f"manifest or project does not validate: {str(exc).splitlines()[0]}") from exc
        if project.id != manifest.project_id:
            raise BundleError("project.json is not the project the manifest names")
        return Bundle(manifest, project, _audio(z, manifest, names), _shows(z, manifest, names))


def _read(z: zipfile.ZipFile, name: str) -> bytes:
    try:
        return read_member(z, name)
    except ZipReadError as exc:
        raise BundleError(str(exc)) from exc


def _audio(z: zipfile.ZipFile, manifest: BundleManifest, names: set[str]) -> bytes | None:
    if manifest.audio_id is None:
        return None
    name = f"audio/{manifest.audio_id}"
    if name not in names:
        raise BundleError(f"the manifest lists audio {manifest.audio_id[:12]}… but the zip lacks it")
    data = _read(z, name)
    if hashlib.sha256(data).hexdigest() != manifest.audio_id:
        raise BundleError("the audio does not match its id")
    return data


def _shows(z: zipfile.ZipFile, manifest: BundleManifest, names: set[str]) -> dict[str, bytes]:
    out = {}
    for digest in manifest.shows:
        name = f"shows/{digest}.wowshow"
        if name not in names:
            raise BundleError(f"the manifest lists show {digest[:12]}… but the zip lacks it")
        data = _read(z, name)
        try:
            header = decode_show(data, verify=True).header
        except ValueError as exc:
            raise BundleError(f"show {digest[:12]}… does not verify: {exc}") from exc
        if header.content_hash != digest:
            raise BundleError(f"show {digest[:12]}… is not the show its name says")
        out[digest] = data
    return out


def manifest_for(
    project: Project, revision: int, audio_id: str | None, shows: list[str], now: datetime
) -> BundleManifest:
    return BundleManifest(
        project_id=project.id, project_revision=revision, audio_id=audio_id, shows=shows, exported_at=now
    )
