"""The showstore service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.app import create_service_app

from wow_showstore.settings import ShowstoreSettings


def create_app(settings: ShowstoreSettings | None = None) -> FastAPI:
    return create_service_app(settings or ShowstoreSettings())
