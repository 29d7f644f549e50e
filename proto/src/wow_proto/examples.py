"""One example payload per message model. Each is validated by a test and written to proto/examples/."""

from __future__ import annotations

import struct
from datetime import UTC, datetime

import numpy as np
from pydantic import BaseModel

from wow_proto.audio import (
    AnalyzeSummary,
    AudioAnalysis,
    AudioInfo,
    AudioStatus,
    BandResult,
    BeatGrid,
    FeatureSet,
    OnsetList,
    RhythmSection,
    SectionList,
    WaveformLevel,
)
from wow_proto.clips import (
    FeatureSource,
    FlashPattern,
    GainStage,
    GradientEffect,
    IntensityParams,
    JetParams,
    LightParams,
    MotionParams,
    SmoothStage,
    StarShape,
    TransitionParams,
    TriggerSource,
)
from wow_proto.commands import (
    Ack,
    AckResult,
    Command,
    CommandKind,
    CommandTarget,
    LightsOffArgs,
    StartAtArgs,
    sign_command,
)
from wow_proto.curves import Curve, Keyframe
from wow_proto.events import Alert, AlertFlag, AudioAnalyzed, Event
from wow_proto.fleet import (
    ActiveShow,
    AlertLog,
    AlertRecord,
    Deviation,
    FleetView,
    RunReport,
    ShowScore,
    VesselView,
)
from wow_proto.geo import GeoPoint, Polygon
from wow_proto.grid import GridAnchor, GridBeats, GridMap, GridSegment
from wow_proto.hil import BusReply, BusRequestEnvelope, HilScore, I2cRead
from wow_proto.operator import (
    Assignment,
    AssignRequest,
    AuditEntry,
    AuditLog,
    CommandRecord,
    CommandRequest,
    FlowStep,
    LiveState,
    NextStep,
    Pairing,
    Position,
    PreflightCheck,
    PreflightReport,
    PreflightRequest,
    SimJob,
    SimJobRequest,
    StartReport,
    StartRequest,
    ToStartReport,
    ToStartRequest,
    UploadReport,
    UploadRequest,
    VesselUpload,
)
from wow_proto.planner import (
    CompileFileOutcome,
    CompileOutcome,
    CompileRequest,
    CsvImportRequest,
    FormationPreview,
    FormationPreviewRequest,
    ImportedProject,
    ImportFileOutcome,
    PreviewPacked,
    PreviewRequest,
    PreviewResponse,
    SampleRun,
    TransitionPreview,
    TransitionPreviewRequest,
    ValidateRequest,
    VesselPreview,
    VideoRequest,
)
from wow_proto.project import (
    AudioRef,
    FleetConfig,
    IntensityClip,
    JetClip,
    LightClip,
    Marker,
    MotionClip,
    Project,
    Tracks,
    TransitionClip,
)
from wow_proto.rest import (
    CheckResult,
    Health,
    JobStatus,
    Problem,
    ProblemFieldError,
    Readiness,
    ServiceInfo,
    ValidationReport,
    Violation,
)
from wow_proto.rtk import RtkCorrection, rtcm3_frame
from wow_proto.show import PackedArray, ShowFile, ShowHeader
from wow_proto.show_codec import VesselArrays, build_show
from wow_proto.sim import SimFaults, TruthSample
from wow_proto.store import (
    BundleManifest,
    ProjectList,
    ProjectSummary,
    RevisionInfo,
    RevisionList,
    ShowList,
    ShowUpload,
    SimValidation,
    SimVesselScore,
    StoredShow,
)
from wow_proto.telemetry import (
    BatteryState,
    ClockStatus,
    JetState,
    LightState,
    LinkStats,
    PoseState,
    StateUncertainty,
    Telemetry,
    VesselMode,
    VesselStatus,
    ZoneLight,
)

EXAMPLE_HASH = "9f2c" + "0" * 60
EXAMPLE_KEY = b"example-signing-key"
_GPS_T = 1_450_000_000.0


def telemetry() -> Telemetry:
    warm = ZoneLight(r=255, g=140, b=20, intensity=0.8)
    return Telemetry(
        vessel_id="vessel-01",
        seq=1234,
        gps_time_s=_GPS_T + 42.0,
        show_time_s=42.0,
        state=PoseState(
            x_m=3.2, y_m=-1.5, heading_rad=1.5708, surge_mps=0.3, sway_mps=0.01, yaw_rate_radps=0.0
        ),
        uncertainty=StateUncertainty(position_std_m=0.012, heading_std_rad=0.01),
        thrust_n=(4.1, 4.0, 3.9, 4.2),
        lights=LightState(
            internal=warm, waterline=warm, submersible=ZoneLight(r=0, g=0, b=255, intensity=0.5)
        ),
        jet=JetState(on=True, height_m=3.5),
        battery=BatteryState(voltage_v=24.6, state_of_charge=0.82, current_a=6.5),
        mode=VesselMode.RUNNING,
        clock=ClockStatus.SYNCED,
        link=LinkStats(rtt_ms=120.0, tx_msgs=4310, rx_msgs=55, dropped_msgs=0, reconnects=1),
        show_hash=EXAMPLE_HASH,
    )


def vessel_status() -> VesselStatus:
    return VesselStatus(
        vessel_id="vessel-01",
        availability="online",
        mode=VesselMode.ARMED,
        show_hash=EXAMPLE_HASH,
        agent_version="0.1.0",
        gps_time_s=_GPS_T,
        home_x_m=-20.0,
        home_y_m=-15.0,
    )


def command() -> Command:
    cmd = Command(
        target=CommandTarget.fleet(),
        kind=CommandKind.START_AT,
        seq=17,
        issued_at_gps_s=_GPS_T,
        expires_at_gps_s=_GPS_T + 30.0,
        nonce="a1b2c3d4e5f60718",
        issuer="operator",
        args=StartAtArgs(start_gps_time_s=_GPS_T + 20.0),
    )
    return sign_command(cmd, EXAMPLE_KEY)


def ack() -> Ack:
    return Ack(
        vessel_id="vessel-01",
        command_seq=17,
        nonce="a1b2c3d4e5f60718",
        kind=CommandKind.START_AT,
        result=AckResult.ACCEPTED,
        gps_time_s=_GPS_T + 0.12,
        show_hash=EXAMPLE_HASH,
    )


def rtk_correction() -> RtkCorrection:
    # Message type 1005 (station coordinates) is 19 bytes; the body here is a placeholder of that length.
    body = bytes([0x3E, 0xD0]) + bytes(17)
    return RtkCorrection(seq=99, gps_time_s=_GPS_T, source="BASE1", rtcm=rtcm3_frame(body))


def event() -> Event:
    data = AudioAnalyzed(audio_id=EXAMPLE_HASH, ok=True, duration_s=180.0, tempo_bpm=120.0)
    return Event.of("audio", "evt-0001", datetime(2026, 12, 13, 12, 0, tzinfo=UTC), data)


def problem() -> Problem:
    return Problem(
        type="https://wayofwater.dev/problems/validation",
        title="Request validation failed",
        status=422,
        detail="1 field is invalid",
        instance="/v1/compile",
        errors=[
            ProblemFieldError(
                loc=["body", "tracks", "motion", 0, "duration_s"],
                pointer="/tracks/motion/0/duration_s",
                msg="Input should be greater than 0",
                type="greater_than",
            )
        ],
    )


def readiness() -> Readiness:
    return Readiness(
        ready=True, service="planner", checks={"redis": CheckResult(ok=True), "mqtt": CheckResult(ok=True)}
    )


def validation_report() -> ValidationReport:
    v = Violation(
        kind="separation",
        vessel_ids=["vessel-03", "vessel-04"],
        t_start_s=31.2,
        t_end_s=32.0,
        magnitude=0.61,
        limit=0.75,
        unit="m",
        clip_id="tr-2",
        message="vessel-03 and vessel-04 come within 0.61 m (need 0.75 m)",
    )
    return ValidationReport(
        ok=False,
        violations=[v],
        min_separation_m=0.61,
        max_speed_mps=0.7,
        max_accel_mps2=0.4,
        elapsed_s=0.004,
    )


def show_file() -> ShowFile:
    header = ShowHeader(
        show_id="example-show",
        vessel_ids=["vessel-01", "vessel-02"],
        origin=GeoPoint(lat_deg=45.4593, lon_deg=12.2750),
        area=Polygon.rectangle(20.0, 20.0),
        duration_s=1.0,
        motion_rate_hz=10.0,
        light_rate_hz=5.0,
        jet_rate_hz=5.0,
        compiler_version="example",
    )
    t = np.linspace(0.0, 1.0, 11)
    vessels = [
        VesselArrays(
            vessel_id=vid,
            x_m=side * 2.0 + 0.2 * t,
            y_m=np.zeros_like(t),
            heading_rad=np.full_like(t, np.pi / 2),
            vx_mps=np.full_like(t, 0.2),
            vy_mps=np.zeros_like(t),
            yaw_rate_radps=np.zeros_like(t),
            lights_rgbi=np.full((6, 3, 4), 200, dtype=np.uint8),
            jet_height_m=np.linspace(0.0, 2.0, 6),
            jet_on=np.array([0, 1, 1, 1, 1, 0], dtype=bool),
        )
        for vid, side in (("vessel-01", -1.0), ("vessel-02", 1.0))
    ]
    return build_show(header, vessels)


def grid_map() -> GridMap:
    """An artist's grid: a pickup beat, 4/4 at 120 BPM, 3/4 at 96 BPM from 16.5 s, one dragged beat."""
    return GridMap(
        source="manual",
        segments=[
            GridSegment(start_s=0.5, tempo_bpm=120.0, beats_per_bar=4),
            GridSegment(start_s=16.5, tempo_bpm=96.0, beats_per_bar=3),
        ],
        anchors=[GridAnchor(beat=0, t_s=0.5), GridAnchor(beat=8, t_s=4.52)],
    )


def project() -> Project:
    tracks = Tracks(
        motion=[
            MotionClip(
                id="m-1", start_s=0.0, duration_s=20.0, label="Circle", params=MotionParams(scale_m=12.0)
            ),
            MotionClip(
                id="m-2",
                start_s=30.0,
                duration_s=30.0,
                label="Star",
                params=MotionParams(
                    shape=StarShape(points=5),
                    scale_m=16.0,
                    curves={
                        "rotation_rad": Curve(
                            keyframes=[Keyframe(t_s=0, value=0), Keyframe(t_s=30, value=1.0)]
                        )
                    },
                ),
            ),
        ],
        transition=[TransitionClip(id="tr-1", start_s=20.0, duration_s=10.0, params=TransitionParams())],
        light=[
            LightClip(
                id="l-1", start_s=0.0, duration_s=60.0, params=LightParams(effect=GradientEffect(by="path"))
            )
        ],
        jet=[JetClip(id="j-1", start_s=30.0, duration_s=30.0, params=JetParams(height_m=4.0))],
        intensity=[
            IntensityClip(
                id="i-1",
                start_s=0.0,
                duration_s=30.0,
                params=IntensityParams(
                    source=FeatureSource(feature="rms"),
                    chain=[GainStage(gain=1.5), SmoothStage(attack_s=0.02, release_s=0.25)],
                ),
            ),
            IntensityClip(
                id="i-2",
                start_s=30.0,
                duration_s=30.0,
                params=IntensityParams(source=TriggerSource(trigger="beats"), pattern=FlashPattern()),
            ),
        ],
    )
    return Project(
        id="example-project",
        name="Example",
        duration_s=60.0,
        fleet=FleetConfig(vessel_count=12),
        audio=AudioRef(audio_id=EXAMPLE_HASH, filename="audio.wav", duration_s=60.0, sample_rate_hz=48000),
        tracks=tracks,
        markers=[Marker(t_s=30.0, label="chorus")],
    )


def all_examples() -> dict[str, BaseModel]:
    """Model name → example instance, for every model in the registry."""
    return {
        "Telemetry": telemetry(),
        "VesselStatus": vessel_status(),
        "Command": command(),
        "Ack": ack(),
        "RtkCorrection": rtk_correction(),
        "Event": event(),
        "Problem": problem(),
        "Health": Health(service="planner"),
        "Readiness": readiness(),
        "ServiceInfo": ServiceInfo(
            service="planner", version="0.1.0", api_version="v1", proto_version="1.0.0"
        ),
        "JobStatus": JobStatus(job_id="job-1", kind="compile", state="running", fraction=0.4),
        "ValidationReport": validation_report(),
        "ShowFile": show_file(),
        "Project": project(),
        "AnalyzeSummary": AnalyzeSummary(
            duration_s=20.0,
            sample_rate_hz=48000,
            tempo_bpm=120.0,
            beats_s=[0.5, 1.0, 1.5, 2.0, 2.5],
            downbeats_s=[0.5, 2.5],
            onsets_s=[0.5, 0.75, 1.0],
            onset_strength=[1.0, 0.2, 0.8],
            sections_s=[0.0],
            elapsed_s=0.4,
        ),
        "AudioInfo": AudioInfo(
            audio_id=EXAMPLE_HASH,
            filename="master.flac",
            format="FLAC",
            sample_rate_hz=48000,
            channels=2,
            duration_s=180.0,
            size_bytes=21_400_000,
            status=AudioStatus.READY,
            progress=1.0,
            tempo_bpm=120.0,
        ),
        "RhythmSection": RhythmSection(
            start_s=0.0, end_s=16.0, tempo_bpm=120.0, beats_per_bar=4, confidence=0.8
        ),
        "GridMap": grid_map(),
        "GridBeats": GridBeats(
            beats_s=[0.0, 0.5, 1.0, 1.5],
            beat_positions=[4, 1, 2, 3],
            bar_numbers=[0, 1, 1, 1],
            tempo_bpm=[120.0, 120.0, 120.0, 120.0],
        ),
        "BeatGrid": BeatGrid(
            tempo_bpm=120.0,
            beats_s=[0.5, 1.0, 1.5, 2.0, 2.5],
            beat_positions=[1, 2, 3, 4, 1],
            downbeats_s=[0.5, 2.5],
        ),
        "OnsetList": OnsetList(onsets_s=[0.5, 0.75], onset_strength=[1.0, 0.3]),
        "SectionList": SectionList(sections_s=[0.0, 32.1, 64.0], energy_peaks_s=[40.2]),
        "WaveformLevel": WaveformLevel(
            level=0, levels=12, samples_per_bucket=256, bucket_s=256 / 48000, min=[-0.2, -0.5], max=[0.3, 0.6]
        ),
        "FeatureSet": FeatureSet(
            frame_rate_hz=93.75,
            n_frames=2,
            format="json",
            arrays={"frame_times_s": [0.0, 0.0107], "rms": [0.1, 0.12]},
        ),
        "BandResult": BandResult(
            band="bass",
            lo_hz=60.0,
            hi_hz=250.0,
            frame_rate_hz=93.75,
            peaks_s=[0.5, 1.0],
            peak_heights=[1.0, 0.93],
        ),
        **_planner_examples(),
        **_store_examples(),
        **_fleet_examples(),
        **_operator_examples(),
        **_flow_examples(),
        "SimFaults": SimFaults(clock_skew_s=0.5, link_cut_until_unix_s=1_797_000_060.0),
        "TruthSample": TruthSample(gps_time_s=1_450_000_042.0, x_m=3.21, y_m=-1.49, heading_rad=1.571),
        "BusRequestEnvelope": BusRequestEnvelope(request=I2cRead(address=0x40, reg=0x02, length=2)),
        "BusReply": BusReply(data=[0x2F, 0xA8]),
        "HilScore": HilScore(
            scenario="lake-moderate",
            show_s=90.0,
            samples=901,
            pos_rmse_m=0.0204,
            heading_rmse_deg=0.71,
            max_pos_err_m=0.064,
            ubx_frames=2280,
            rtcm_frames=108,
            pwm_reads=11_400,
            faults_seen=["heading_unconverged"],
        ),
    }


def sim_validation() -> SimValidation:
    return SimValidation(
        scenario="lake-moderate",
        seed=0,
        vessels=8,
        show_s=180.0,
        pos_rmse_m=0.019,
        heading_rmse_deg=0.7,
        max_deviation_m=0.09,
        min_separation_m=2.1,
        max_deviation_limit_m=0.5,
        min_separation_limit_m=0.75,
        passed=True,
        ran_at=datetime(2026, 12, 13, 12, 0, tzinfo=UTC),
        wall_s=21.0,
        per_vessel=[SimVesselScore(vessel_id="vessel-01", pos_rmse_m=0.018, max_pos_err_m=0.07)],
    )


def _flow_examples() -> dict[str, BaseModel]:
    line = VesselUpload(
        vessel_id="vessel-01", slot_id="vessel-01", result="completed", show_hash=EXAMPLE_HASH, ok=True
    )
    check = PreflightCheck(name="battery", vessel_id="vessel-01", ok=True, detail="state of charge 96%")
    report = PreflightReport(
        content_hash=EXAMPLE_HASH, ok=True, checked_at_gps_s=1_450_000_020.0, checks=[check]
    )
    job_req = SimJobRequest(content_hash=EXAMPLE_HASH)
    upload = UploadReport(content_hash=EXAMPLE_HASH, ok=True, vessels=[line])
    step = FlowStep(
        step="upload",
        at_gps_s=1_450_000_001.0,
        ok=True,
        who="operator",
        summary="show 5f2a9c0d1e3b on 1 of 1 vessels",
        content_hash=EXAMPLE_HASH,
    )
    nxt = NextStep(action="sim", label="Validate in SITL", why="preflight needs a SITL pass")
    return {
        "FlowStep": step,
        "NextStep": nxt,
        "LiveState": LiveState(
            content_hash=EXAMPLE_HASH,
            upload=upload,
            modes={"vessel-01": "loaded"},
            next_steps=[nxt],
            log=[step],
        ),
        "UploadRequest": UploadRequest(content_hash=EXAMPLE_HASH),
        "UploadReport": UploadReport(content_hash=EXAMPLE_HASH, ok=True, vessels=[line]),
        "SimJobRequest": job_req,
        "SimJob": SimJob(job_id="0123456789abcdef", request=job_req, state="done", result=sim_validation()),
        "SimValidation": sim_validation(),
        "PreflightRequest": PreflightRequest(content_hash=EXAMPLE_HASH),
        "PreflightCheck": check,
        "PreflightReport": report,
        "ToStartRequest": ToStartRequest(content_hash=EXAMPLE_HASH),
        "ToStartReport": ToStartReport(
            content_hash=EXAMPLE_HASH,
            depart_gps_time_s=1_450_000_002.0,
            arrive_gps_time_s=1_450_000_080.0,
            longest_m=12.4,
            accepted=["vessel-01"],
        ),
        "StartRequest": StartRequest(content_hash=EXAMPLE_HASH, countdown_s=10.0),
        "StartReport": StartReport(
            content_hash=EXAMPLE_HASH,
            start_gps_time_s=1_450_000_030.0,
            countdown_s=10.0,
            preflight=report,
            armed=["vessel-01"],
            accepted=["vessel-01"],
        ),
    }


def _operator_examples() -> dict[str, BaseModel]:
    cmd = command()
    entry = AuditEntry(
        at=datetime(2026, 12, 13, 12, 0, tzinfo=UTC),
        who="operator",
        event="issued",
        kind=cmd.kind.value,
        target="vessel-01",
        seq=cmd.seq,
        nonce=cmd.nonce,
    )
    return {
        "CommandRequest": CommandRequest(vessel_id="vessel-01", args=LightsOffArgs()),
        "CommandRecord": CommandRecord(command=cmd, acks=[ack()]),
        "AuditEntry": entry,
        "AuditLog": AuditLog(entries=[entry]),
        "Position": Position(id="vessel-01", x_m=1.0, y_m=2.0),
        "AssignRequest": AssignRequest(
            vessels=[Position(id="boat-7", x_m=0.2, y_m=0.1)],
            slots=[Position(id="vessel-01", x_m=0.0, y_m=0.0)],
        ),
        "Pairing": Pairing(vessel_id="boat-7", slot_id="vessel-01", distance_m=0.22),
        "Assignment": Assignment(
            pairs=[Pairing(vessel_id="boat-7", slot_id="vessel-01", distance_m=0.22)],
            unassigned_vessels=[],
            unfilled_slots=[],
            total_m=0.22,
        ),
    }


def _fleet_examples() -> dict[str, BaseModel]:
    active = ActiveShow(content_hash=EXAMPLE_HASH, start_gps_time_s=1_450_000_030.0)
    dev = Deviation(
        show_time_s=12.3,
        position_m=0.02,
        heading_rad=0.01,
        expected_x_m=4.0,
        expected_y_m=2.0,
        expected_heading_rad=1.57,
    )
    view = VesselView(
        vessel_id="vessel-01",
        telemetry=telemetry(),
        status=vessel_status(),
        deviation=dev,
        last_seen_gps_s=1_450_000_042.5,
        clock_offset_s=0.12,
    )
    score = ShowScore(samples=1800, pos_rmse_m=0.021, heading_rmse_rad=0.012, max_pos_m=0.08)
    alert = AlertRecord(
        at_gps_s=1_450_000_050.0,
        alert=Alert(vessel_id="vessel-03", flag=AlertFlag.STALE_CLOCK, active=True, message="stale-clock"),
    )
    return {
        "ShowScore": score,
        "AlertRecord": alert,
        "AlertLog": AlertLog(alerts=[alert]),
        "RunReport": RunReport(
            content_hash=EXAMPLE_HASH,
            vessels={"vessel-01": score},
            max_deviation_m=0.08,
            min_separation_m=2.1,
            flags_raised=[alert],
        ),
        "ActiveShow": active,
        "Deviation": dev,
        "VesselView": view,
        "FleetView": FleetView(gps_time_s=1_450_000_042.6, active_show=active, vessels=[view]),
    }


def _store_examples() -> dict[str, BaseModel]:
    when = datetime(2026, 12, 13, 12, 0, tzinfo=UTC)
    summary = ProjectSummary(id=project().id, name="Lakeside premiere", revision=3, updated_at=when)
    stored = StoredShow(
        content_hash=EXAMPLE_HASH,
        show_id="7f3e9a2c-1b4d-4e8f-9a6b-2c5d7e8f9a0b",
        project_id=project().id,
        project_revision=3,
        size_bytes=512_000,
        stored_at=when,
        report=validation_report(),
    )
    revision = RevisionInfo(revision=3, saved_at=when, name="Lakeside premiere")
    return {
        "ProjectSummary": summary,
        "ProjectList": ProjectList(projects=[summary]),
        "RevisionInfo": revision,
        "RevisionList": RevisionList(project_id=project().id, revisions=[revision]),
        "StoredShow": stored,
        "ShowList": ShowList(shows=[stored]),
        "BundleManifest": BundleManifest(
            project_id=project().id,
            project_revision=3,
            audio_id=EXAMPLE_HASH,
            shows=[EXAMPLE_HASH],
            exported_at=when,
        ),
        "ShowUpload": ShowUpload(project_revision=3, show=b"\x1f\x8b", report=validation_report()),
    }


def audio_analysis() -> AudioAnalysis:
    return AudioAnalysis(
        audio_id=EXAMPLE_HASH,
        duration_s=2.0,
        beats=BeatGrid(tempo_bpm=120.0, beats_s=[0.5, 1.0, 1.5], beat_positions=[1, 2, 3], downbeats_s=[0.5]),
        onsets=OnsetList(onsets_s=[0.5, 1.0], onset_strength=[1.0, 0.6]),
        sections=SectionList(sections_s=[0.0], energy_peaks_s=[1.0]),
        features=FeatureSet(
            frame_rate_hz=2.0,
            n_frames=3,
            format="json",
            arrays={"frame_times_s": [0.0, 0.5, 1.0], "rms": [0.1, 0.5, 0.2], "band_bass": [0.0, 1.0, 0.3]},
        ),
    )


def _planner_examples() -> dict[str, BaseModel]:
    proj = project()
    motion = proj.tracks.motion[0].params
    formation = FormationPreview(
        t_s=[0.0], x_m=[[1.0], [2.0]], y_m=[[0.0], [0.5]], heading_rad=[[1.57], [1.57]]
    )
    return {
        "AudioAnalysis": audio_analysis(),
        "CompileRequest": CompileRequest(project=proj, analysis=audio_analysis()),
        "CompileOutcome": CompileOutcome(
            content_hash=EXAMPLE_HASH,
            show_id="7f3e9a2c-1b4d-4e8f-9a6b-2c5d7e8f9a0b",
            size_bytes=512_000,
            report=validation_report(),
            clips_rendered=3,
            elapsed_s=0.12,
        ),
        "VideoRequest": VideoRequest(width_px=1280, height_px=720, fps=25.0, title="Lagoon, final cut"),
        "CompileFileOutcome": CompileFileOutcome(
            path="/home/artist/shows/lagoon.wowshow",
            content_hash=EXAMPLE_HASH,
            size_bytes=512_000,
            vessels=12,
            duration_s=180.0,
            elapsed_s=1.9,
            report=validation_report(),
        ),
        "CsvImportRequest": CsvImportRequest(
            files={"boat-01.csv": "t,x,y\n0,0,0\n10,5,0\n", "boat-02.csv": "t,x,y\n0,0,3\n10,5,3\n"}, fleet=12
        ),
        "ImportedProject": ImportedProject(
            project=proj, notes=["2 paths sampled at 5 Hz over 10.0 s"], music_filename="music.mp3"
        ),
        "ImportFileOutcome": ImportFileOutcome(
            project="/home/artist/shows/lagoon.project.json",
            vessels=12,
            duration_s=180.0,
            music="/home/artist/shows/music.mp3",
            notes=["heights dropped: the file flies up to 80.0 m; the boats stay on the water"],
        ),
        "PreviewRequest": PreviewRequest(
            project=proj,
            t0_s=10.0,
            t1_s=20.0,
            rate_hz=5.0,
            base_preview_id="0a1b2c3d4e5f60718293a4b5c6d7e8f9",
        ),
        "PreviewResponse": PreviewResponse(
            t_s=[10.0],
            vessels=[
                VesselPreview(
                    vessel_id="vessel-01",
                    x_m=[1.0],
                    y_m=[2.0],
                    heading_rad=[1.57],
                    rgb=[[[255, 0, 0]] * 3],
                    jet_m=[3.0],
                )
            ],
            report=validation_report(),
            elapsed_s=0.02,
        ),
        "PreviewPacked": PreviewPacked(
            preview_id="5f0c3a9e2b7d4c61a8e9f0b1c2d3e4f5",
            base_preview_id="0a1b2c3d4e5f60718293a4b5c6d7e8f9",
            t0_s=10.0,
            rate_hz=10.0,
            n_samples=50,
            vessel_ids=["vessel-01"],
            runs=[SampleRun(first=12, count=1)],
            motion=PackedArray(dtype="<f4", shape=[1, 1, 4], data=struct.pack("<4f", 1.0, 2.0, 1.5, 3.0)),
            rgb=PackedArray(dtype="<u1", shape=[1, 1, 9], data=bytes([255, 0, 0] * 3)),
            report=validation_report(),
            elapsed_s=0.02,
        ),
        "ValidateRequest": ValidateRequest(project=proj),
        "FormationPreviewRequest": FormationPreviewRequest(params=motion, vessel_count=2, t_s=[0.0]),
        "FormationPreview": formation,
        "TransitionPreviewRequest": TransitionPreviewRequest(
            start=motion, end=motion, fleet=proj.fleet, duration_s=10.0
        ),
        "TransitionPreview": TransitionPreview(formation=formation, report=validation_report()),
    }
