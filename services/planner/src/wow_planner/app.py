"""The planner service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.app import create_service_app
from wow_kit.problems import install_body_limit

from wow_planner.api import router
from wow_planner.service import lifespan_hook
from wow_planner.settings import PlannerSettings


def create_app(settings: PlannerSettings | None = None) -> FastAPI:
    settings = settings or PlannerSettings()
    app = create_service_app(settings, routers=[router], hooks=[lifespan_hook(settings)])
    install_body_limit(app, settings.max_body_mb * 1024 * 1024)
    return app
