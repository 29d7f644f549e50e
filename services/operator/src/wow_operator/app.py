"""The operator service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.app import create_service_app

from wow_operator import flow, simjobs
from wow_operator.api import router
from wow_operator.commands import lifespan_hook
from wow_operator.settings import OperatorSettings


def create_app(settings: OperatorSettings | None = None) -> FastAPI:
    settings = settings or OperatorSettings()
    return create_service_app(
        settings,
        routers=[router],
        hooks=[lifespan_hook(settings), flow.lifespan_hook(settings), simjobs.lifespan_hook()],
    )
