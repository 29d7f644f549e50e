"""The gateway: one origin for the Studio and every service (``/api/<service>/…``).

It streams requests and responses through unchanged (SSE included), so the browser never needs CORS.
In docker compose, Caddy plays this role.
"""

from __future__ import annotations

import contextlib
from collections.abc import AsyncIterator
from pathlib import Path
from typing import ClassVar

import httpx
from fastapi import APIRouter, FastAPI, Request, Response
from fastapi.responses import HTMLResponse, StreamingResponse
from fastapi.staticfiles import StaticFiles
from pydantic import Field, field_validator
from pydantic_settings import SettingsConfigDict
from starlette.background import BackgroundTask
from wow_kit.app import create_service_app
from wow_kit.problems import TOO_LARGE, TOO_LARGE_TITLE, ProblemError
from wow_kit.serve import serve
from wow_kit.settings import ServiceSettings

_HOP_BY_HOP = {
    "connection",
    "keep-alive",
    "transfer-encoding",
    "te",
    "trailer",
    "upgrade",
    "host",
    "content-length",
}


class GatewaySettings(ServiceSettings):
    model_config = SettingsConfigDict(env_prefix="WOW_GATEWAY_", extra="ignore", frozen=True)
    service_name: ClassVar[str] = "gateway"
    port: int = 8700
    mqtt_url: str | None = None
    redis_url: str | None = None
    upstreams: dict[str, str] = Field(default_factory=dict, description="service name → base URL")
    body_limits_mb: dict[str, int] = Field(
        default_factory=dict, description="service name → largest request body it takes [MB]"
    )
    default_body_limit_mb: int = Field(
        default=16, gt=0, description="For services not in body_limits_mb [MB]"
    )
    web_dir: Path | None = None

    def body_limit_bytes(self, service: str) -> int:
        return self.body_limits_mb.get(service, self.default_body_limit_mb) * 1024 * 1024

    @field_validator("mqtt_url", "redis_url", mode="before")
    @classmethod
    def _empty_is_none(cls, v: object) -> object:
        return None if v == "" else v


def _proxy_router(settings: GatewaySettings, client_holder: dict[str, httpx.AsyncClient]) -> APIRouter:
    router = APIRouter()

    @router.api_route(
        "/api/{service}/{path:path}",
        methods=["GET", "POST", "PUT", "PATCH", "DELETE", "HEAD"],
        include_in_schema=False,
    )
    async def proxy(service: str, path: str, request: Request) -> Response:
        base = settings.upstreams.get(service)
        if base is None:
            raise ProblemError(404, "Not Found", f"no service named {service!r}", slug="no-such-service")
        limit = settings.body_limit_bytes(service)
        declared = request.headers.get("content-length", "")
        if declared.isdigit() and int(declared) > limit:
            raise _too_large(service, limit)  # here, before a byte of the body is read or sent on
        headers = {k: v for k, v in request.headers.items() if k.lower() not in _HOP_BY_HOP}
        headers["x-forwarded-prefix"] = f"/api/{service}"
        upstream = client_holder["client"].build_request(
            request.method,
            f"{base}/{path}",
            params=request.query_params,
            headers=headers,
            content=_capped(request.stream(), limit),
        )
        try:
            resp = await client_holder["client"].send(upstream, stream=True)
        except _BodyTooLargeError as exc:
            raise _too_large(service, limit) from exc
        except httpx.TransportError as exc:
            if isinstance(exc.__cause__, _BodyTooLargeError) or isinstance(
                exc.__context__, _BodyTooLargeError
            ):
                raise _too_large(service, limit) from exc
            raise ProblemError(
                502, "Bad Gateway", f"{service} is unreachable: {exc}", slug="upstream"
            ) from exc
        out_headers = {k: v for k, v in resp.headers.items() if k.lower() not in _HOP_BY_HOP}
        return StreamingResponse(
            resp.aiter_raw(), status_code=resp.status_code, headers=out_headers, background=_closer(resp)
        )

    return router


def _too_large(service: str, limit: int) -> ProblemError:
    detail = f"{service} takes request bodies of at most {limit} bytes"
    return ProblemError(413, TOO_LARGE_TITLE, detail, slug=TOO_LARGE)


class _BodyTooLargeError(Exception):
    """A streamed (chunked) request body crossed its service's limit."""


async def _capped(chunks: AsyncIterator[bytes], limit: int) -> AsyncIterator[bytes]:
    """The body as it arrives, cut off (and the upstream request aborted) once it passes limit bytes."""
    seen = 0
    async for chunk in chunks:
        seen += len(chunk)
        if seen > limit:
            raise _BodyTooLargeError
        yield chunk


def _closer(resp: httpx.Response) -> BackgroundTask:
    return BackgroundTask(resp.aclose)


def _landing(settings: GatewaySettings) -> str:
    rows = "".join(f'<li><a href="/api/{n}/docs">{n}</a> — {u}</li>' for n, u in settings.upstreams.items())
    return (
        "<!doctype html><title>Way of Water</title><h1>Way of Water</h1>"
        "<p>The Studio build (web/dist) is not present; the services are:</p>"
        f"<ul>{rows}</ul>"
    )


def create_app(settings: GatewaySettings | None = None) -> FastAPI:
    settings = settings or GatewaySettings()
    holder: dict[str, httpx.AsyncClient] = {}

    @contextlib.asynccontextmanager
    async def http_client(_ctx: object) -> AsyncIterator[None]:
        async with httpx.AsyncClient(timeout=httpx.Timeout(30.0, read=None)) as client:
            holder["client"] = client
            yield

    app = create_service_app(settings, routers=[_proxy_router(settings, holder)], hooks=[http_client])
    web = settings.web_dir
    if web is not None and (web / "index.html").exists():
        app.mount("/", StaticFiles(directory=web, html=True), name="studio")
    else:

        @app.get("/", response_class=HTMLResponse, include_in_schema=False)
        async def landing() -> str:
            return _landing(settings)

    return app


def main() -> None:
    serve(create_app, GatewaySettings)  # type: ignore[arg-type]


if __name__ == "__main__":
    main()
