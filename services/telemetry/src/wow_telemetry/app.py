"""The telemetry service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.app import create_service_app

from wow_telemetry.api import router
from wow_telemetry.service import lifespan_hook
from wow_telemetry.settings import TelemetrySettings


def create_app(settings: TelemetrySettings | None = None) -> FastAPI:
    settings = settings or TelemetrySettings()
    return create_service_app(settings, routers=[router], hooks=[lifespan_hook(settings)])
