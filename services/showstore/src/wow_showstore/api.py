"""The show store's REST surface (/v1): projects with revisions and optimistic concurrency, immutable shows.

Every project response carries ``ETag: "r<revision>"``. Updating or deleting needs ``If-Match`` with the
revision the client last saw: without it 428, with a stale one 412 (and the current ETag), so two browser
tabs never silently overwrite each other.
"""

from __future__ import annotations

import contextlib
import hashlib
from collections.abc import AsyncIterator, Iterator
from typing import Annotated

from fastapi import APIRouter, Depends, Header, Path, Request, Response
from fastapi.responses import FileResponse, JSONResponse
from wow_kit.auth import Authorized, SimWorker, require_reader
from wow_kit.context import ServiceContext
from wow_kit.download import attachment
from wow_kit.problems import ProblemError
from wow_proto.events import ShowStored
from wow_proto.project import Project
from wow_proto.show_codec import ShowIntegrityError, decode_show
from wow_proto.store import ProjectList, RevisionList, ShowList, ShowUpload, SimValidation, StoredShow

from wow_showstore import bundle
from wow_showstore.repository import ConflictError, NotFoundError, Repository
from wow_showstore.settings import ShowstoreSettings

router = APIRouter(prefix="/v1", tags=["showstore"], dependencies=[Depends(require_reader)])
ProjectId = Annotated[str, Path(pattern=r"^[0-9a-f-]{36}$")]
ShowHash = Annotated[str, Path(pattern=r"^[0-9a-f]{64}$")]
SHOW_MEDIA = "application/vnd.wow.show+gzip"


def _repo(request: Request) -> Repository:
    repo: Repository = request.app.state.repository
    return repo


def _ctx(request: Request) -> ServiceContext:
    ctx: ServiceContext = request.app.state.ctx
    return ctx


def etag(revision: int) -> str:
    return f'"r{revision}"'


def _revision_of(if_match: str | None) -> int:
    if if_match is None:
        raise ProblemError(428, "Precondition required", "send If-Match with the ETag you last saw")
    tag = if_match.strip().removeprefix("W/").strip('"')
    if not tag.startswith("r") or not tag[1:].isdigit():
        raise ProblemError(412, "Precondition failed", f"If-Match {if_match!r} is not a project ETag")
    return int(tag[1:])


def _project_response(project: Project, revision: int, status: int = 200) -> JSONResponse:
    return JSONResponse(project.model_dump(mode="json"), status_code=status, headers={"ETag": etag(revision)})


@contextlib.contextmanager
def _mapped() -> Iterator[None]:
    try:
        yield
    except NotFoundError as exc:
        raise ProblemError(404, "Not found", f"no such project, revision or show: {exc}") from exc
    except ConflictError as exc:
        raise ProblemError(
            412,
            "Precondition failed",
            f"{exc}; reload it and apply your change again",
            headers={"ETag": etag(exc.current)},
        ) from exc


@router.post("/projects", status_code=201, response_model=Project)
async def create_project(project: Project, request: Request, _who: Authorized) -> JSONResponse:
    with _mapped():
        try:
            revision = await _repo(request).create(project)
        except ConflictError as exc:
            raise ProblemError(409, "Project exists", f"project {project.id} already exists") from exc
    return _project_response(project, revision, 201)


@router.get("/projects", response_model=ProjectList)
async def list_projects(request: Request) -> ProjectList:
    return ProjectList(projects=await _repo(request).summaries())


@router.get("/projects/{project_id}", response_model=Project)
async def get_project(project_id: ProjectId, request: Request) -> JSONResponse:
    with _mapped():
        project, revision = await _repo(request).get(project_id)
    return _project_response(project, revision)


@router.put("/projects/{project_id}", response_model=Project)
async def update_project(
    project_id: ProjectId,
    project: Project,
    request: Request,
    _who: Authorized,
    if_match: Annotated[str | None, Header()] = None,
) -> JSONResponse:
    if project.id != project_id:
        raise ProblemError(422, "Id mismatch", f"the document's id {project.id} is not {project_id}")
    expected = _revision_of(if_match)
    with _mapped():
        revision = await _repo(request).update(project, expected)
    return _project_response(project, revision)


@router.delete("/projects/{project_id}", status_code=204)
async def delete_project(
    project_id: ProjectId,
    request: Request,
    _who: Authorized,
    if_match: Annotated[str | None, Header()] = None,
) -> Response:
    expected = _revision_of(if_match)
    with _mapped():
        await _repo(request).delete(project_id, expected)
    return Response(status_code=204)


@router.get("/projects/{project_id}/revisions", response_model=RevisionList)
async def revisions(project_id: ProjectId, request: Request) -> RevisionList:
    with _mapped():
        return RevisionList(project_id=project_id, revisions=await _repo(request).revisions(project_id))


@router.get("/projects/{project_id}/revisions/{revision}", response_model=Project)
async def get_revision(project_id: ProjectId, revision: int, request: Request) -> JSONResponse:
    with _mapped():
        project, rev = await _repo(request).get(project_id, revision)
    return _project_response(project, rev)


@router.post("/projects/{project_id}/shows", status_code=201, response_model=StoredShow)
async def put_show(
    project_id: ProjectId, upload: ShowUpload, request: Request, _who: Authorized
) -> StoredShow:
    """Store a compiled show (verified against its content hash) for one revision of the project."""
    repo = _repo(request)
    with _mapped():
        await repo.get(project_id, upload.project_revision)
    try:
        show = decode_show(upload.show, verify=True)
    except (ShowIntegrityError, ValueError) as exc:
        raise ProblemError(
            422, "Not a show", f"the show does not decode or verify: {exc}", slug="show"
        ) from exc
    if show.header.project_id not in (None, project_id):
        raise ProblemError(
            422, "Wrong project", f"the show was compiled from project {show.header.project_id}"
        )
    meta = StoredShow(
        content_hash=show.header.content_hash,
        show_id=show.header.show_id,
        project_id=project_id,
        project_revision=upload.project_revision,
        size_bytes=len(upload.show),
        stored_at=repo.utc_now(),
        report=upload.report,
    )
    stored = await repo.put_show(meta, upload.show)
    _ctx(request).publish_event(
        ShowStored(show_id=stored.show_id, content_hash=stored.content_hash, project_id=project_id)
    )
    return stored


@router.get("/projects/{project_id}/shows", response_model=ShowList)
async def shows_of(project_id: ProjectId, request: Request) -> ShowList:
    return ShowList(shows=await _repo(request).shows_of(project_id))


@router.get("/shows/{content_hash}", response_model=StoredShow)
async def show_meta(content_hash: ShowHash, request: Request) -> StoredShow:
    with _mapped():
        return await _repo(request).show(content_hash)


@router.put("/shows/{content_hash}/sim", response_model=StoredShow)
async def put_sim(
    content_hash: ShowHash, sim: SimValidation, request: Request, _who: SimWorker
) -> StoredShow:
    """Attach a SITL validation (the operator's sim job) to a stored show; preflight reads it."""
    with _mapped():
        return await _repo(request).set_sim(content_hash, sim)


@router.get("/shows/{content_hash}/file", response_class=FileResponse)
async def show_file(content_hash: ShowHash, request: Request) -> FileResponse:
    """The show file itself: what vessels fetch over shore WiFi."""
    repo = _repo(request)
    with _mapped():
        await repo.show(content_hash)
    return FileResponse(repo.show_path(content_hash), media_type=SHOW_MEDIA)


@router.put("/audio/{audio_id}", status_code=204)
async def put_audio(audio_id: ShowHash, request: Request, _who: Authorized) -> Response:
    """Archive a project's master audio, addressed by the sha256 of its bytes (checked)."""
    raw = await request.body()
    if hashlib.sha256(raw).hexdigest() != audio_id:
        raise ProblemError(422, "Hash mismatch", "the body's sha256 is not the audio id in the path")
    _repo(request).put_audio(audio_id, raw)
    return Response(status_code=204)


@router.get("/audio/{audio_id}")
async def get_audio(audio_id: ShowHash, request: Request) -> Response:
    raw = _repo(request).audio(audio_id)
    if raw is None:
        raise ProblemError(404, "Not found", f"no archived audio {audio_id}")
    return Response(raw, media_type="application/octet-stream")


@router.get("/projects/{project_id}/bundle")
async def export_bundle(project_id: ProjectId, request: Request) -> Response:
    """A zip with the current project revision, its archived audio and every show compiled from it."""
    repo = _repo(request)
    with _mapped():
        project, revision = await repo.get(project_id)
        shows = await repo.shows_of(project_id)
    audio_id = project.audio.audio_id if project.audio else None
    audio = repo.audio(audio_id) if audio_id else None
    files = {s.content_hash: repo.show_path(s.content_hash).read_bytes() for s in shows}
    manifest = bundle.manifest_for(
        project, revision, audio_id if audio else None, list(files), repo.utc_now()
    )
    raw = bundle.pack(bundle.Bundle(manifest, project, audio, files))
    name = f"{project.name[:40] or project_id}.wowbundle.zip".replace("/", "_")
    return Response(raw, media_type="application/zip", headers=attachment(name))


@router.post("/bundles", status_code=201)
async def import_bundle(request: Request, _who: Authorized) -> JSONResponse:
    """Import a bundle as a new project (409 if the id exists); checked whole before anything is written."""
    try:
        b = bundle.unpack(await request.body())
    except bundle.BundleError as exc:
        raise ProblemError(422, "Not a bundle", str(exc), slug="bundle") from exc
    repo = _repo(request)
    try:
        revision = await repo.create(b.project)
    except ConflictError as exc:
        raise ProblemError(409, "Project exists", f"project {b.project.id} already exists") from exc
    if b.audio is not None and b.manifest.audio_id:
        repo.put_audio(b.manifest.audio_id, b.audio)
    for raw in b.shows.values():
        header = decode_show(raw, verify=True).header
        meta = StoredShow(
            content_hash=header.content_hash,
            show_id=header.show_id,
            project_id=b.project.id,
            project_revision=revision,
            size_bytes=len(raw),
            stored_at=repo.utc_now(),
        )
        await repo.put_show(meta, raw)
    return _project_response(b.project, revision, 201)


def lifespan_hook(settings: ShowstoreSettings):  # type: ignore[no-untyped-def]
    @contextlib.asynccontextmanager
    async def hook(ctx: ServiceContext) -> AsyncIterator[None]:
        ctx.extras["repository"] = Repository(
            ctx.require_redis(),
            settings.redis_key,
            settings.data_dir / "showstore",
            ctx.clock.wall_s,
        )
        yield

    return hook
