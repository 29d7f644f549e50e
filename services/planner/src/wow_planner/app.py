"""The planner service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.app import create_service_app
from wow_kit.heavy import preload_apart

from wow_planner.api import router
from wow_planner.service import lifespan_hook
from wow_planner.settings import PlannerSettings


def create_app(settings: PlannerSettings | None = None) -> FastAPI:
    settings = settings or PlannerSettings()
    # Exports and imports are rare: the worker starts with the first, not with the service.
    preload_apart("wow_planner.interop.apart")
    return create_service_app(settings, routers=[router], hooks=[lifespan_hook(settings)])
