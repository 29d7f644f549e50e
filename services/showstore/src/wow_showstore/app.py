"""The showstore service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.app import create_service_app

from wow_showstore.api import lifespan_hook, router
from wow_showstore.settings import ShowstoreSettings


def create_app(settings: ShowstoreSettings | None = None) -> FastAPI:
    settings = settings or ShowstoreSettings()
    return create_service_app(settings, routers=[router], hooks=[lifespan_hook(settings)])
