"""The planner's REST surface (/v1): compile jobs, job status and results, shows, previews, validation."""

from __future__ import annotations

import asyncio
import contextlib
import functools
import time
from typing import Annotated, Literal

import numpy as np
import numpy.typing as npt
from fastapi import APIRouter, Depends, Path, Query, Request
from fastapi.responses import FileResponse, Response
from wow_kit.auth import Authorized, require_reader
from wow_kit.heavy import run_apart, run_heavy
from wow_kit.problems import ProblemError
from wow_proto.events import JobState
from wow_proto.ids import vessel_ids
from wow_proto.planner import (
    CompileOutcome,
    CompileRequest,
    CsvImportRequest,
    FormationPreview,
    FormationPreviewRequest,
    ImportedProject,
    PreviewPacked,
    PreviewRequest,
    PreviewResponse,
    TransitionPreview,
    TransitionPreviewRequest,
    ValidateRequest,
    VideoRequest,
)
from wow_proto.project import MotionClip, Project, TransitionClip
from wow_proto.rest import JobStatus, ValidationReport
from wow_proto.show_sampler import Show

from wow_planner.compile.audio import AudioContext, AudioFeatureError
from wow_planner.compile.compiler import Rendered
from wow_planner.compile.motion import UnplayableProjectError, plan_motion
from wow_planner.interop.apart import skyc_of_show, vviz_of_show
from wow_planner.interop.audio_asset import AudioAssetError, mp3_from_bytes
from wow_planner.interop.paths_import import PathsImport, PathsImportError, import_csv, import_skyc
from wow_planner.motion.formation import sample_formation
from wow_planner.motion.limits import limits_for
from wow_planner.motion.shapes import ShapeError
from wow_planner.motion.trajectory import Trajectory
from wow_planner.motion.validate import validate
from wow_planner.music import show_music
from wow_planner.preview import EmptyWindowError, Window, as_lists, as_packed, pack, sample_window
from wow_planner.service import PlannerService
from wow_planner.video_jobs import VideoJobs

router = APIRouter(prefix="/v1", tags=["planner"], dependencies=[Depends(require_reader)])
JobId = Annotated[str, Path(pattern=r"^[0-9a-f-]{36}$")]
ShowHash = Annotated[str, Path(pattern=r"^[0-9a-f]{64}$")]
SHOW_MEDIA = "application/vnd.wow.show+gzip"


def _svc(request: Request) -> PlannerService:
    svc: PlannerService = request.app.state.planner
    return svc


@router.post("/compile", status_code=202, response_model=JobStatus)
async def compile_show(req: CompileRequest, request: Request, _who: Authorized) -> JobStatus:
    """Queue a compile; poll GET /v1/jobs/{id} (progress also goes out on MQTT)."""
    svc = _svc(request)
    project = await svc.project_for(req)  # fail now, not in the worker: no such project, or too large
    _bounded(svc, project)
    status = await svc.queue.submit(req.model_dump_json().encode())
    svc.event(status.job_id, JobState.QUEUED, 0.0, "queued")
    return status


@router.get("/jobs/{job_id}", response_model=JobStatus)
async def job(job_id: JobId, request: Request) -> JobStatus:
    status = await _svc(request).queue.status(job_id)
    if status is None:
        raise ProblemError(404, "No such job", f"job {job_id} is unknown or has expired")
    return status


@router.get("/jobs/{job_id}/result", response_model=CompileOutcome)
async def job_result(job_id: JobId, request: Request) -> CompileOutcome:
    svc = _svc(request)
    raw = await svc.queue.result(job_id)
    if raw is None:
        status = await svc.queue.status(job_id)
        if status is None:
            raise ProblemError(404, "No such job", f"job {job_id} is unknown or has expired")
        raise ProblemError(
            409, "Not finished", f"job {job_id} is {status.state.value}: {status.message or ''}"
        )
    return CompileOutcome.model_validate_json(raw)


@router.get("/shows/{content_hash}", response_class=FileResponse)
async def show_file(content_hash: ShowHash, request: Request) -> FileResponse:
    path = _svc(request).show_path(content_hash)
    if path is None:
        raise ProblemError(404, "No such show", f"no compiled show has hash {content_hash}")
    return FileResponse(path, media_type=SHOW_MEDIA, filename=f"{content_hash[:12]}.wowshow")


ExportZone = Literal["internal", "waterline", "submersible", "brightest"]


async def _compiled_file(svc: PlannerService, content_hash: str) -> bytes:
    path = svc.show_path(content_hash)
    if path is None:
        raise ProblemError(404, "No such show", f"no compiled show has hash {content_hash}")
    return await asyncio.to_thread(path.read_bytes)


@router.get(
    "/shows/{content_hash}/skyc",
    response_class=Response,
    responses={200: {"content": {"application/zip": {}}, "description": "A Skybrush .skyc file"}},
)
async def show_skyc(
    content_hash: ShowHash,
    request: Request,
    zone: ExportZone = "waterline",
    tolerance_m: Annotated[float, Query(gt=0, le=1, description="How far the curve may stray [m]")] = 0.01,
    music: bool = True,
) -> Response:
    """A compiled show as Skybrush .skyc: fitted Bézier paths, one light (``zone``), yaw, and the music as
    MP3 at the project's audio offset. ``X-Wow-Max-Error-M`` says how far the curve strays from the show."""
    svc = _svc(request)
    raw = await _compiled_file(svc, content_hash)
    found = None
    if music:
        show = await asyncio.to_thread(Show.from_bytes, raw)
        with contextlib.suppress(ProblemError):  # the store is down: the show goes out without its music
            found = await show_music(svc, show)
    mp3 = None
    if found is not None:
        with contextlib.suppress(AudioAssetError):  # the show without its music; the header says so
            mp3 = await run_heavy(mp3_from_bytes, found.raw)  # ffmpeg's time, not the GIL's
    done = await run_apart(
        skyc_of_show, raw, zone, tolerance_m, mp3, found.filename if found else None,
        found.offset_s if found else 0.0,
    )  # fmt: skip
    if done.max_error_m > tolerance_m:
        raise ProblemError(
            422, "Cannot fit", f"the closest fit strays {done.max_error_m:.4f} m (limit {tolerance_m} m)"
        )
    headers = {
        "Content-Disposition": f'attachment; filename="{content_hash[:12]}.skyc"',
        "X-Wow-Max-Error-M": f"{done.max_error_m:.5f}",
        "X-Wow-Music": "included" if mp3 is not None else ("missing" if music else "left out"),
    }
    return Response(done.raw, media_type="application/zip", headers=headers)


@router.get(
    "/shows/{content_hash}/vviz",
    response_class=Response,
    responses={200: {"content": {"application/json": {}}, "description": "A .vviz file (Finale 3D)"}},
)
async def show_vviz(content_hash: ShowHash, request: Request, zone: ExportZone = "waterline") -> Response:
    """A compiled show as .vviz for Finale 3D: positions and one light per vessel, jets as event tags."""
    raw = await _compiled_file(_svc(request), content_hash)
    done = await run_apart(vviz_of_show, raw, zone)
    headers = {"Content-Disposition": f'attachment; filename="{content_hash[:12]}.vviz"'}
    return Response(done, media_type="application/json", headers=headers)


@router.post(
    "/import/skyc",
    response_model=ImportedProject,
    openapi_extra={
        "requestBody": {
            "content": {"application/octet-stream": {"schema": {"type": "string", "format": "binary"}}},
            "required": True,
            "description": "The .skyc file's bytes (any content type is read as the raw ZIP)",
        }
    },
)
async def import_skyc_file(
    request: Request,
    filename: Annotated[
        str, Query(max_length=255, description="The file's name, for the project")
    ] = "show.skyc",
    fleet: Annotated[int | None, Query(ge=1, le=2000, description="Vessels in the fleet [1]")] = None,
) -> ImportedProject:
    """A Skybrush .skyc show (the raw ZIP as the body) as a project of imported paths."""
    raw = await request.body()
    try:
        done = await run_apart(functools.partial(import_skyc, max_vessels=fleet), raw, filename)
    except PathsImportError as exc:
        raise ProblemError(422, "Cannot import", str(exc), slug="import") from exc
    return _imported(done)


@router.post("/import/csv", response_model=ImportedProject)
async def import_csv_files(req: CsvImportRequest) -> ImportedProject:
    """One CSV per vehicle as a project of imported paths."""
    try:
        done = await run_apart(functools.partial(import_csv, max_vessels=req.fleet), req.files)
    except PathsImportError as exc:
        raise ProblemError(422, "Cannot import", str(exc), slug="import") from exc
    return _imported(done)


def _imported(done: PathsImport) -> ImportedProject:
    music = done.music[0][:255] if done.music is not None else None
    notes = [*done.notes, *([f"the music {music} is in the file: upload it in the Studio"] if music else [])]
    return ImportedProject(project=done.project, notes=notes, music_filename=music)


def _videos(request: Request) -> VideoJobs:
    jobs: VideoJobs = request.app.state.videos
    return jobs


VideoJobId = Annotated[str, Path(pattern=r"^[0-9a-f-]{36}$")]


@router.post("/shows/{content_hash}/video", status_code=202, response_model=JobStatus)
async def video_job(
    content_hash: ShowHash, req: VideoRequest, request: Request, _who: Authorized
) -> JobStatus:
    """Render a compiled show as a preview video with its music; poll GET /v1/video-jobs/{id}."""
    return await _videos(request).submit(content_hash, req)


@router.get("/video-jobs/{job_id}", response_model=JobStatus)
async def video_status(job_id: VideoJobId, request: Request) -> JobStatus:
    return _videos(request).status(job_id)


@router.get("/video-jobs/{job_id}/video", response_class=FileResponse)
async def video_file(job_id: VideoJobId, request: Request) -> FileResponse:
    path = _videos(request).video(job_id)
    return FileResponse(path, media_type="video/mp4", filename=f"show-preview-{job_id[:8]}.mp4")


def _bounded(svc: PlannerService, project: Project) -> None:
    """Refuse a project whose render would not fit this planner, before any of it is computed."""
    size = project.fleet.vessel_count * project.duration_s
    limit = svc.settings.max_vessel_seconds
    if size > limit:
        detail = (
            f"{project.fleet.vessel_count} vessels × {project.duration_s:.0f} s = {size:.0f} vessel-seconds; "
            f"this planner renders at most {limit:.0f}"
        )
        raise ProblemError(413, "Project too large to render", detail, slug="too-large")


async def _rendered(svc: PlannerService, project: Project, req: PreviewRequest | ValidateRequest) -> Rendered:
    _bounded(svc, project)
    try:
        audio = await svc.audio_for(project, req.analysis)
        rendered = await asyncio.to_thread(svc.render, project, audio)
        _finite(rendered.plan.pos_m, rendered.plan.heading_rad, rendered.heights_m)
        return rendered
    except AudioFeatureError as exc:
        raise ProblemError(422, "Audio feature missing", str(exc), slug="audio-feature") from exc
    except CLIENT_NUMBERS as exc:
        raise ProblemError(422, "Project cannot be flown", _why(exc), slug="unplayable") from exc


CLIENT_NUMBERS = (UnplayableProjectError, ShapeError, ValueError, ArithmeticError, RuntimeWarning)
"""What computing on a document's numbers raises when they are out of any sensible range (a separation of
1e300 m, a curve to 1e308): the document's fault, so a 422, never a 500."""


def _why(exc: BaseException) -> str:
    if isinstance(exc, UnplayableProjectError | ShapeError):
        return str(exc)
    return f"its numbers are out of range for the computation ({type(exc).__name__}: {exc})"


MAX_ABS_RESULT = 1.0e6
"""Largest magnitude a position [m], heading [rad] or height [m] may have in an answer: far beyond any
show, and still rounded and written as JSON without overflow."""


def _finite(*arrays: npt.NDArray[np.float64]) -> None:
    for a in arrays:
        with np.errstate(invalid="ignore"):
            ok = bool(np.all(np.abs(a) <= MAX_ABS_RESULT))
        if not ok:
            raise UnplayableProjectError("the result holds positions or headings out of any sensible range")


@router.post("/preview", response_model=PreviewResponse)
async def preview(req: PreviewRequest, request: Request) -> PreviewResponse:
    """A decimated render of a time window, for the Studio's 3D view; incremental after an edit."""
    t0 = time.perf_counter()
    r, w = await _window(req, request)
    return as_lists(w, r, time.perf_counter() - t0)


@router.post("/preview/packed", response_model=PreviewPacked)
async def preview_packed(req: PreviewRequest, request: Request) -> Response:
    """The same window as ``/v1/preview``, as two packed arrays: what the Studio loads after every edit.

    With ``base_preview_id`` naming a preview this planner still holds for the same window, the answer is a
    patch: only the runs of samples that changed. Otherwise it is the whole window."""
    t0 = time.perf_counter()
    svc = _svc(request)
    r = await _rendered(svc, req.project, req)
    base = svc.previews.get(req.base_preview_id)

    def build() -> bytes:
        packed = pack(_sample(req, r), req)
        preview_id = svc.previews.put(packed)
        out = as_packed(packed, r, time.perf_counter() - t0, preview_id, base)
        # Already a validated model: skip FastAPI's second validation pass over megabytes of base64.
        return out.to_json_bytes()

    return Response(await asyncio.to_thread(build), media_type="application/json")


async def _window(req: PreviewRequest, request: Request) -> tuple[Rendered, Window]:
    r = await _rendered(_svc(request), req.project, req)
    return r, _sample(req, r)


def _sample(req: PreviewRequest, r: Rendered) -> Window:
    try:
        return sample_window(req, r)
    except EmptyWindowError as exc:
        raise ProblemError(422, "Empty window", str(exc), slug="window") from exc
    except CLIENT_NUMBERS as exc:
        raise ProblemError(422, "Window cannot be sampled", _why(exc), slug="window") from exc


@router.post("/validate", response_model=ValidationReport)
async def validate_project(req: ValidateRequest, request: Request) -> ValidationReport:
    return (await _rendered(_svc(request), req.project, req)).report


@router.post("/preview/formation", response_model=FormationPreview)
async def preview_formation(req: FormationPreviewRequest) -> FormationPreview:
    try:
        f = await asyncio.to_thread(sample_formation, req.params, req.vessel_count, np.asarray(req.t_s))
        _finite(f.pos_m, f.heading_rad)
    except CLIENT_NUMBERS as exc:
        raise ProblemError(422, "Shape cannot be drawn", _why(exc), slug="shape") from exc
    return FormationPreview(
        t_s=req.t_s,
        x_m=np.round(f.pos_m[..., 0], 4).tolist(),
        y_m=np.round(f.pos_m[..., 1], 4).tolist(),
        heading_rad=np.round(f.heading_rad, 4).tolist(),
    )


@router.post("/preview/transition", response_model=TransitionPreview)
async def preview_transition(req: TransitionPreviewRequest) -> TransitionPreview:
    """The move from one formation to the next, as the compiler would plan it, with its validation."""
    hold = 1.0
    d = req.duration_s
    mk = {"id": "00000000-0000-4000-8000-000000000001", "start_s": 0.0, "duration_s": hold}
    clips = [
        MotionClip.model_validate({**mk, "params": req.start.model_dump()}),
        MotionClip.model_validate(
            {
                **mk,
                "id": "00000000-0000-4000-8000-000000000002",
                "start_s": hold + d,
                "params": req.end.model_dump(),
            }
        ),
    ]
    trans = TransitionClip.model_validate(
        {
            "id": "00000000-0000-4000-8000-000000000003",
            "start_s": hold,
            "duration_s": d,
            "params": req.transition.model_dump(),
        }
    )
    t = np.arange(0.0, 2 * hold + d + 1e-9, 1.0 / req.rate_hz)
    try:
        plan = await asyncio.to_thread(plan_motion, clips, [trans], req.fleet, t, AudioContext.silence())
        _finite(plan.pos_m, plan.heading_rad)
        traj = Trajectory(t, plan.pos_m, plan.heading_rad)
        ids = vessel_ids(req.fleet.vessel_count)
        report = await asyncio.to_thread(validate, traj, limits_for(req.fleet), ids)
    except CLIENT_NUMBERS as exc:
        raise ProblemError(422, "Transition cannot be flown", _why(exc), slug="unplayable") from exc
    inside = (t >= hold - 1e-9) & (t <= hold + d + 1e-9)
    return TransitionPreview(
        formation=FormationPreview(
            t_s=np.round(t[inside] - hold, 4).tolist(),
            x_m=np.round(plan.pos_m[:, inside, 0], 4).tolist(),
            y_m=np.round(plan.pos_m[:, inside, 1], 4).tolist(),
            heading_rad=np.round(plan.heading_rad[:, inside], 4).tolist(),
        ),
        report=report,
        warnings=plan.warnings,
    )
