"""``create_service_app``: the one way a shore service becomes a FastAPI app.

Nothing connects at import time or in the factory: clients open in the lifespan and close after it.
"""

from __future__ import annotations

import contextlib
from collections.abc import AsyncIterator, Callable, Sequence
from contextlib import AbstractAsyncContextManager

from fastapi import APIRouter, FastAPI, Request, Response
from fastapi.responses import JSONResponse
from wow_proto import API_VERSION, PROTO_VERSION
from wow_proto.rest import CheckResult, Health, Link, LinkRequest, Readiness, ServiceInfo

from wow_kit.auth import CAP_PARAM, Reader, link_key, mint_capability
from wow_kit.context import Clock, ServiceContext
from wow_kit.logging import configure_logging
from wow_kit.metrics import Metrics
from wow_kit.mqtt import MqttClient
from wow_kit.problems import install_body_limit, install_problem_handlers
from wow_kit.redis import create_redis, redis_ok
from wow_kit.settings import ServiceSettings

ServiceHook = Callable[[ServiceContext], AbstractAsyncContextManager[None]]
"""Runs inside the lifespan after clients exist: register MQTT routes, start workers, clean up after."""


def create_service_app(
    settings: ServiceSettings,
    *,
    version: str = "0.1.0",
    routers: Sequence[APIRouter] = (),
    hooks: Sequence[ServiceHook] = (),
    clock: Clock | None = None,
    configure_logs: bool = False,
) -> FastAPI:
    name = settings.service_name
    metrics = Metrics(name)
    ctx = ServiceContext(settings=settings, metrics=metrics, clock=clock or Clock())

    @contextlib.asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        async with contextlib.AsyncExitStack() as stack:
            await _open_clients(ctx, stack)
            for hook in hooks:
                await stack.enter_async_context(hook(ctx))
            for name, value in ctx.extras.items():
                setattr(app.state, name, value)
            if ctx.mqtt is not None:
                await ctx.mqtt.start()
            yield

    if configure_logs:
        configure_logging(name, settings.log_level, json_lines=settings.log_json)
    app = FastAPI(
        title=f"Way of Water {name}", version=version, lifespan=lifespan, root_path=settings.root_path
    )
    app.state.settings = settings
    app.state.ctx = ctx
    install_problem_handlers(app)
    install_body_limit(app, settings.max_body_bytes)
    _install_metrics_middleware(app, metrics)
    app.include_router(_ops_router(ctx, version))
    for router in routers:
        app.include_router(router)
    return app


async def _open_clients(ctx: ServiceContext, stack: contextlib.AsyncExitStack) -> None:
    s = ctx.settings
    if s.redis_url:
        ctx.redis = create_redis(s.redis_url)
        stack.push_async_callback(ctx.redis.aclose)
    if s.mqtt_url:
        ctx.mqtt = MqttClient(
            s.mqtt_url,
            client_id=f"{s.service_name}-{s.port}-{id(ctx):x}",
            metrics=ctx.metrics,
            username=s.mqtt_username,
            password=s.mqtt_password.get_secret_value() if s.mqtt_username else None,
            queue_size=s.mqtt_queue_size,
        )
        stack.push_async_callback(ctx.mqtt.stop)


def _ops_router(ctx: ServiceContext, version: str) -> APIRouter:
    router = APIRouter(tags=["ops"])
    name = ctx.settings.service_name

    @router.get("/healthz", response_model=Health)
    async def healthz() -> Health:
        return Health(service=name)

    @router.get("/readyz", response_model=Readiness, responses={503: {"model": Readiness}})
    async def readyz() -> JSONResponse:
        checks: dict[str, CheckResult] = {}
        if ctx.redis is not None:
            ok, detail = await redis_ok(ctx.redis)
            checks["redis"] = CheckResult(ok=ok, detail=detail)
        if ctx.mqtt is not None:
            checks["mqtt"] = CheckResult(ok=ctx.mqtt.connected, detail=ctx.mqtt.stats.last_error)
        for check, probe in ctx.ready_checks.items():
            ok, detail = probe()
            checks[check] = CheckResult(ok=ok, detail=detail)
        ready = all(c.ok for c in checks.values())
        body = Readiness(ready=ready, service=name, checks=checks)
        return JSONResponse(body.model_dump(mode="json"), status_code=200 if ready else 503)

    @router.get("/metrics", response_class=Response)
    async def metrics() -> Response:
        return Response(ctx.metrics.render(), media_type="text/plain; version=0.0.4")

    @router.post("/v1/links", response_model=Link)
    async def links(req: LinkRequest, _who: Reader) -> Link:
        """A capability link for one GET path of this service (see wow_kit.auth)."""
        expires = int(ctx.clock.wall_s() + req.ttl_s)
        key = link_key(ctx.settings.signing_key.get_secret_value())
        cap = mint_capability(req.path, key, expires)
        return Link(url=f"{req.path}?{CAP_PARAM}={cap}", expires_unix_s=expires)

    @router.get("/v1/info", response_model=ServiceInfo)
    async def info() -> ServiceInfo:
        return ServiceInfo(
            service=name, version=version, api_version=API_VERSION, proto_version=PROTO_VERSION
        )

    return router


def _install_metrics_middleware(app: FastAPI, metrics: Metrics) -> None:
    @app.middleware("http")
    async def count(request: Request, call_next: Callable[[Request], object]) -> Response:
        response: Response = await call_next(request)  # type: ignore[misc]
        route = request.scope.get("route")
        path = getattr(route, "path", "unmatched")
        metrics.http_requests.labels(request.method, path, str(response.status_code)).inc()
        return response


def service_context(request: Request) -> ServiceContext:
    ctx: ServiceContext = request.app.state.ctx
    return ctx
