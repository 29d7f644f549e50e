"""REST surface of the audio service (/v1/audio…)."""

from __future__ import annotations

import asyncio
import pathlib
import tempfile
from typing import Annotated, Literal

import numpy as np
from fastapi import APIRouter, Depends, Path, Query, Request
from fastapi.responses import FileResponse, JSONResponse
from wow_kit.auth import Authorized, require_reader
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
from wow_proto.grid import GridMap, grid_from_beats

from wow_audio import documents, results, tempo_map
from wow_audio.analysis.bands import BandError, PeakQuery, band_peaks, band_range
from wow_audio.analysis.decode import AudioRejectedError
from wow_audio.intake import Checked, kept_file
from wow_audio.rhythm import section_notation
from wow_audio.service import AudioService
from wow_audio.upload import Received, UploadError, declared_too_large, receive_upload

AudioId = Annotated[str, Path(pattern=r"^[0-9a-f]{64}$", description="sha256 of the file")]
router = APIRouter(prefix="/v1/audio", tags=["audio"], dependencies=[Depends(require_reader)])


def _svc(request: Request) -> AudioService:
    svc: AudioService = request.app.state.audio
    return svc


@router.post("", status_code=201, response_model=AudioInfo, responses={200: {"model": AudioInfo}})
async def upload(request: Request, _who: Authorized) -> JSONResponse:
    """Upload a track (multipart/form-data, field `file`). The same bytes always get the same id."""
    svc = _svc(request)
    limit = svc.settings.max_upload_bytes
    if declared_too_large(request.headers.get("content-length"), limit):
        detail = (
            f"{request.headers['content-length']} bytes declared; the limit is {limit // (1024 * 1024)} MB"
        )
        raise ProblemError(413, "Upload refused", detail, slug="too-large")
    try:
        received = await receive_upload(
            request.stream(), request.headers.get("content-type"), svc.tmp_dir, svc.settings.max_upload_bytes
        )
    except UploadError as exc:
        raise ProblemError(exc.status, "Upload refused", str(exc), slug=exc.reason) from exc
    try:
        received, checked = await asyncio.to_thread(_kept, received, svc.settings.max_duration_min * 60)
    except AudioRejectedError as exc:
        received.path.unlink(missing_ok=True)
        raise ProblemError(422, "Not usable audio", str(exc), slug=exc.reason) from exc
    except BaseException:
        received.path.unlink(missing_ok=True)
        raise
    info, created = await svc.register(received, checked)
    return JSONResponse(
        info.model_dump(mode="json"),
        status_code=201 if created else 200,
        headers={"Location": f"/v1/audio/{info.audio_id}"},
    )


def _kept(received: Received, max_duration_s: float) -> tuple[Received, Checked]:
    """The upload as the store keeps it: a re-encoded file's bytes, and so its id, replace what was sent."""
    kept = kept_file(received.path, max_duration_s)
    if kept.sha256 is None:
        return received, kept.checked
    return Received(kept.path, kept.sha256, kept.size_bytes, received.filename), kept.checked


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


@router.get("/{audio_id}/grid", response_model=GridMap)
async def analysed_grid(audio_id: AudioId, request: Request) -> GridMap:
    """The analysis' beats as an editable grid (every beat anchored): where an artist's correction starts.
    422 when the track has no steady pulse: then a grid is set by hand, tapped or imported."""
    f = await _svc(request).features(audio_id)
    if not f.rhythm_steady or len(f.beats_s) < 2:
        raise ProblemError(
            422, "No beat grid", "the track has no steady pulse; set the grid by hand", slug="no-pulse"
        )
    bpb = f.beats_per_bar if len(f.beats_per_bar) == len(f.beats_s) else np.full(len(f.beats_s), 4)
    notation = section_notation(f.beats_s, f.rhythm_sections)
    return grid_from_beats(f.beats_s, f.beat_positions, bpb, "analysis", notation)


async def _body(request: Request, limit: int) -> bytes:
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > limit:
        raise ProblemError(413, "Too large", f"the body is larger than {limit} bytes", slug="too-large")
    chunks: list[bytes] = []
    size = 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise ProblemError(413, "Too large", f"the body is larger than {limit} bytes", slug="too-large")
        chunks.append(chunk)
    return b"".join(chunks)


@router.post("/{audio_id}/grid/midi", response_model=GridMap)
async def grid_from_midi_file(
    audio_id: AudioId,
    request: Request,
    _who: Authorized,
    offset_s: Annotated[
        float, Query(ge=-600, le=600, description="Track time of the MIDI's time 0 [s]")
    ] = 0.0,
) -> GridMap:
    """A grid from a MIDI file's tempo map (the raw file as the body). Refused, with the reason, when it
    does not match the audio's length or holds no tempo map."""
    svc = _svc(request)
    info = await svc.info(audio_id)
    data = await _body(request, tempo_map.MAX_MIDI_BYTES)
    try:
        return await asyncio.to_thread(tempo_map.grid_from_midi, data, info.duration_s, offset_s)
    except tempo_map.TempoMapError as exc:
        raise ProblemError(422, "Tempo map refused", str(exc), slug=exc.reason) from exc


@router.post("/{audio_id}/grid/click", response_model=GridMap)
async def grid_from_click_file(audio_id: AudioId, request: Request, _who: Authorized) -> GridMap:
    """A grid from a click track of the song (a WAV, FLAC, AIFF, OGG, MP3 or M4A file as the body)."""
    svc = _svc(request)
    info = await svc.info(audio_id)
    data = await _body(request, svc.settings.max_upload_bytes)
    try:
        return await asyncio.to_thread(_click_grid, data, info.duration_s, svc.tmp_dir)
    except (tempo_map.TempoMapError, AudioRejectedError) as exc:
        raise ProblemError(422, "Click track refused", str(exc), slug=exc.reason) from exc


def _click_grid(data: bytes, audio_duration_s: float, tmp_dir: pathlib.Path) -> GridMap:
    from wow_audio.analysis.decode import MAX_DURATION_S, probe
    from wow_audio.analysis.pipeline import mono_from_file
    from wow_audio.intake import flac_from_mp4, is_mp4

    tmp_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile(dir=tmp_dir, suffix=".audio") as fh:
        fh.write(data)
        fh.flush()
        path = pathlib.Path(fh.name)
        if is_mp4(path):
            flac_from_mp4(path, MAX_DURATION_S)  # cut nearer the song's length, a long click would fit it
        probe(path)
        mono, sr = mono_from_file(path)
    tempo_map.check_length(len(mono) / sr, audio_duration_s, "click track")
    return tempo_map.grid_from_click(mono, sr)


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
