"""The showstore service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.app import create_service_app
from wow_kit.problems import install_body_limit

from wow_showstore.api import lifespan_hook, router
from wow_showstore.settings import ShowstoreSettings


def create_app(settings: ShowstoreSettings | None = None) -> FastAPI:
    settings = settings or ShowstoreSettings()
    app = create_service_app(settings, routers=[router], hooks=[lifespan_hook(settings)])
    install_body_limit(app, settings.max_body_mb * 1024 * 1024)
    return app
