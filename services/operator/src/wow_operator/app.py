"""The operator service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.apart import document_models, warm_hook
from wow_kit.app import create_service_app
from wow_proto.operator import AssignRequest

from wow_operator import flow, simjobs
from wow_operator.api import router
from wow_operator.commands import lifespan_hook
from wow_operator.settings import OperatorSettings


def create_app(settings: OperatorSettings | None = None) -> FastAPI:
    settings = settings or OperatorSettings()
    app = create_service_app(
        settings,
        routers=[router],
        hooks=[
            lifespan_hook(settings),
            flow.lifespan_hook(settings),
            simjobs.lifespan_hook(),
            warm_hook("wow_operator.assign"),
        ],
    )
    document_models(app, AssignRequest)  # /v1/assign reads its own body, off the event loop
    return app
