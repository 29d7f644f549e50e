"""The audio service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.app import create_service_app

from wow_audio.api import router
from wow_audio.service import lifespan_hook
from wow_audio.settings import AudioSettings


def create_app(settings: AudioSettings | None = None) -> FastAPI:
    settings = settings or AudioSettings()
    app = create_service_app(settings, routers=[router], hooks=[lifespan_hook(settings)])
    app.state.audio_settings = settings
    return app
