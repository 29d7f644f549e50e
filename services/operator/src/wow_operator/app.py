"""The operator service app."""

from __future__ import annotations

from fastapi import FastAPI
from wow_kit.app import create_service_app

from wow_operator.settings import OperatorSettings


def create_app(settings: OperatorSettings | None = None) -> FastAPI:
    return create_service_app(settings or OperatorSettings())
