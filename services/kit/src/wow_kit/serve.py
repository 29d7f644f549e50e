"""Run a service app under uvicorn, with settings from its environment prefix."""

from __future__ import annotations

import gc
import socket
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
    # What the imports built lives as long as the process: frozen, a full collection no longer walks it, and
    # a collection the service's own garbage triggers pauses the event loop for a fraction as long.
    gc.collect()
    gc.freeze()
    # A socket the supervisor holds: the port cannot be lost between its choice and the bind, and a client
    # that calls while the service restarts waits in the backlog instead of being refused.
    inherited = [socket.socket(fileno=settings.listen_fd)] if settings.listen_fd is not None else None
    uvicorn.Server(config).run(sockets=inherited)
