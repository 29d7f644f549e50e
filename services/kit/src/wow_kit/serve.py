"""Run a service app under uvicorn, with settings from its environment prefix."""

from __future__ import annotations

from collections.abc import Callable

import uvicorn
from fastapi import FastAPI

from wow_kit.logging import configure_logging
from wow_kit.settings import ServiceSettings


def serve(factory: Callable[[ServiceSettings], FastAPI], settings_cls: type[ServiceSettings]) -> None:
    settings = settings_cls()
    configure_logging(settings.service_name, settings.log_level, json_lines=settings.log_json)
    app = factory(settings)
    config = uvicorn.Config(
        app, host=settings.host, port=settings.port, log_config=None, access_log=False, lifespan="on"
    )
    uvicorn.Server(config).run()
