"""The planner service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.app import create_service_app

from wow_planner.settings import PlannerSettings


def create_app(settings: PlannerSettings | None = None) -> FastAPI:
    return create_service_app(settings or PlannerSettings())
