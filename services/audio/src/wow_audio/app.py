"""The audio service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.app import create_service_app

from wow_audio.settings import AudioSettings


def create_app(settings: AudioSettings | None = None) -> FastAPI:
    return create_service_app(settings or AudioSettings())
