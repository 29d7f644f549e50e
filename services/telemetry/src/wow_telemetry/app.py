"""The telemetry service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.app import create_service_app

from wow_telemetry.settings import TelemetrySettings


def create_app(settings: TelemetrySettings | None = None) -> FastAPI:
    return create_service_app(settings or TelemetrySettings())
