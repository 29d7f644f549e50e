"""Every model that crosses a process boundary, by name."""

from __future__ import annotations

from pydantic import BaseModel

from wow_proto.audio import (
    AnalyzeSummary,
    AudioAnalysis,
    AudioInfo,
    BandResult,
    BeatGrid,
    FeatureSet,
    OnsetList,
    SectionList,
    WaveformLevel,
)
from wow_proto.commands import Ack, Command
from wow_proto.events import Event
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
from wow_proto.operator import (
    Assignment,
    AssignRequest,
    AuditEntry,
    AuditLog,
    CommandRecord,
    CommandRequest,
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
)
from wow_proto.planner import (
    CompileOutcome,
    CompileRequest,
    FormationPreview,
    FormationPreviewRequest,
    PreviewRequest,
    PreviewResponse,
    TransitionPreview,
    TransitionPreviewRequest,
    ValidateRequest,
)
from wow_proto.project import Project
from wow_proto.rest import Health, JobStatus, Problem, Readiness, ServiceInfo, ValidationReport
from wow_proto.rtk import RtkCorrection
from wow_proto.show import ShowFile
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
    StoredShow,
)
from wow_proto.telemetry import Telemetry, VesselStatus

MODELS: dict[str, type[BaseModel]] = {
    m.__name__: m
    for m in (
        Telemetry,
        VesselStatus,
        Command,
        Ack,
        RtkCorrection,
        Event,
        Problem,
        Health,
        Readiness,
        ServiceInfo,
        JobStatus,
        ValidationReport,
        ShowFile,
        Project,
        AnalyzeSummary,
        AudioInfo,
        BeatGrid,
        OnsetList,
        SectionList,
        WaveformLevel,
        FeatureSet,
        BandResult,
        AudioAnalysis,
        CompileRequest,
        CompileOutcome,
        PreviewRequest,
        PreviewResponse,
        ValidateRequest,
        FormationPreviewRequest,
        FormationPreview,
        TransitionPreviewRequest,
        TransitionPreview,
        ProjectSummary,
        ProjectList,
        RevisionInfo,
        RevisionList,
        StoredShow,
        ShowList,
        ShowUpload,
        BundleManifest,
        ActiveShow,
        Deviation,
        VesselView,
        FleetView,
        CommandRequest,
        CommandRecord,
        AuditEntry,
        AuditLog,
        Position,
        AssignRequest,
        Pairing,
        Assignment,
        UploadRequest,
        UploadReport,
        SimJobRequest,
        SimJob,
        SimValidation,
        PreflightRequest,
        PreflightCheck,
        PreflightReport,
        StartRequest,
        StartReport,
        ToStartRequest,
        ToStartReport,
        ShowScore,
        AlertRecord,
        AlertLog,
        RunReport,
        SimFaults,
        TruthSample,
    )
}
