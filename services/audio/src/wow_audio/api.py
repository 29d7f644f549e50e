"""REST surface of the audio service (/v1/audio…)."""

from __future__ import annotations

import asyncio
from typing import Annotated, Literal

from fastapi import APIRouter, Path, Query, Request
from fastapi.responses import FileResponse, JSONResponse
from wow_kit.auth import Authorized
from wow_kit.problems import ProblemError
from wow_proto.audio import (
    AudioAnalysis,
    AudioInfo,
    BandResult,
    BeatGrid,
    FeatureSet,
    OnsetList,
    SectionList,
    WaveformLevel,
)
from wow_proto.clips import BANDS_HZ

from wow_audio import documents, results
from wow_audio.analysis.bands import BandError, PeakQuery, band_peaks, band_range
from wow_audio.analysis.decode import AudioRejectedError
from wow_audio.intake import check_file
from wow_audio.service import AudioService
from wow_audio.upload import UploadError, receive_upload

AudioId = Annotated[str, Path(pattern=r"^[0-9a-f]{64}$", description="sha256 of the file")]
router = APIRouter(prefix="/v1/audio", tags=["audio"])


def _svc(request: Request) -> AudioService:
    svc: AudioService = request.app.state.audio
    return svc


@router.post("", status_code=201, response_model=AudioInfo, responses={200: {"model": AudioInfo}})
async def upload(request: Request, _who: Authorized) -> JSONResponse:
    """Upload a track (multipart/form-data, field `file`). The same bytes always get the same id."""
    svc = _svc(request)
    try:
        received = await receive_upload(
            request.stream(), request.headers.get("content-type"), svc.tmp_dir, svc.settings.max_upload_bytes
        )
    except UploadError as exc:
        raise ProblemError(exc.status, "Upload refused", str(exc), slug=exc.reason) from exc
    try:
        checked = await asyncio.to_thread(check_file, received.path, svc.settings.max_duration_min * 60)
    except AudioRejectedError as exc:
        received.path.unlink(missing_ok=True)
        raise ProblemError(422, "Not usable audio", str(exc), slug=exc.reason) from exc
    info, created = await svc.register(received, checked)
    return JSONResponse(
        info.model_dump(mode="json"),
        status_code=201 if created else 200,
        headers={"Location": f"/v1/audio/{info.audio_id}"},
    )


@router.get("/{audio_id}", response_model=AudioInfo)
async def get_info(audio_id: AudioId, request: Request) -> AudioInfo:
    return await _svc(request).info(audio_id)


_MEDIA = {"WAV": "audio/wav", "FLAC": "audio/flac", "OGG": "audio/ogg", "MP3": "audio/mpeg"}


@router.get("/{audio_id}/file", response_class=FileResponse)
async def audio_file(audio_id: AudioId, request: Request) -> FileResponse:
    """The uploaded bytes, for the Studio's player (Range requests answered, so it can seek)."""
    svc = _svc(request)
    info = await svc.info(audio_id)
    path = svc.file_of(info)
    if not path.exists():
        raise ProblemError(404, "No such audio", f"the file for {audio_id} is gone", slug="no-file")
    media = _MEDIA.get(info.format.upper(), "application/octet-stream")
    return FileResponse(
        path, media_type=media, headers={"Cache-Control": "public, max-age=31536000, immutable"}
    )


@router.get("/{audio_id}/features", response_model=FeatureSet)
async def features(
    audio_id: AudioId, request: Request, format: Literal["json", "f32"] = "json"
) -> FeatureSet:
    """Frame times and every per-frame feature; `format=f32` packs each array as base64 float32."""
    return documents.feature_set(await _svc(request).features(audio_id), format)


@router.get("/{audio_id}/analysis", response_model=AudioAnalysis)
async def analysis(audio_id: AudioId, request: Request) -> AudioAnalysis:
    """Beats, onsets, sections and packed features in one document: what the show compiler reads."""
    return documents.analysis(audio_id, await _svc(request).features(audio_id))


@router.get("/{audio_id}/beats", response_model=BeatGrid)
async def beats(audio_id: AudioId, request: Request) -> BeatGrid:
    return documents.beat_grid(await _svc(request).features(audio_id))


@router.get("/{audio_id}/onsets", response_model=OnsetList)
async def onsets(audio_id: AudioId, request: Request) -> OnsetList:
    return documents.onset_list(await _svc(request).features(audio_id))


@router.get("/{audio_id}/sections", response_model=SectionList)
async def sections(audio_id: AudioId, request: Request) -> SectionList:
    return documents.section_list(await _svc(request).features(audio_id))


@router.get("/{audio_id}/waveform", response_model=WaveformLevel)
async def waveform(
    audio_id: AudioId, request: Request, level: Annotated[int, Query(ge=0, le=32)] = 0
) -> WaveformLevel:
    svc = _svc(request)
    info = await svc.ready_info(audio_id)
    levels = await asyncio.to_thread(results.load_waveform, svc.paths, audio_id)
    if level >= len(levels):
        raise ProblemError(
            422, "No such level", f"level {level} does not exist; 0…{len(levels) - 1} do", slug="level"
        )
    lo, hi = levels[level]
    spb = 256 * 2**level
    return WaveformLevel(
        level=level,
        levels=len(levels),
        samples_per_bucket=spb,
        bucket_s=spb / info.sample_rate_hz,
        min=lo.round(5).tolist(),
        max=hi.round(5).tolist(),
    )


@router.get("/{audio_id}/bands/{band}", response_model=BandResult)
async def band(
    audio_id: AudioId,
    band: Annotated[
        str, Path(pattern=r"^[a-z_]{1,32}$", description=f"one of {', '.join(BANDS_HZ)}, or custom")
    ],
    request: Request,
    height: Annotated[float | None, Query(ge=0, le=1, description="Minimum peak height [1]")] = None,
    distance: Annotated[float | None, Query(gt=0, description="Minimum peak spacing [s]")] = None,
    prominence: Annotated[float | None, Query(ge=0, le=1, description="Minimum prominence [1]")] = None,
    lo: Annotated[float | None, Query(ge=0, description="Custom band lower edge [Hz]")] = None,
    hi: Annotated[float | None, Query(gt=0, description="Custom band upper edge [Hz]")] = None,
    envelope: bool = False,
) -> BandResult:
    """A band's peaks with find_peaks semantics; the envelope itself is cached per band in Redis."""
    svc = _svc(request)
    info = await svc.ready_info(audio_id)
    try:
        lo_hz, hi_hz = band_range(band, lo, hi, info.sample_rate_hz / 2)
    except BandError as exc:
        raise ProblemError(422, "Bad band", str(exc), slug="band") from exc
    env = await svc.band_envelope(info, band, lo_hz, hi_hz)
    rate = info.sample_rate_hz / results.HOP
    times, heights = band_peaks(env, rate, PeakQuery(height, distance, prominence))
    return BandResult(
        band=band,
        lo_hz=lo_hz,
        hi_hz=hi_hz,
        frame_rate_hz=rate,
        peaks_s=times.round(5).tolist(),
        peak_heights=heights.round(5).tolist(),
        envelope=env.astype(float).round(5).tolist() if envelope else None,
    )
