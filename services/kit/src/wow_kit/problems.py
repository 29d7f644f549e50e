"""RFC 9457 problem+json for every error a service returns."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

import redis.exceptions
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import ValidationError
from starlette.datastructures import Headers
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send
from wow_proto.rest import Problem, ProblemFieldError

PROBLEM_JSON = "application/problem+json"
PROBLEM_BASE = "https://wayofwater.dev/problems/"
TOO_LARGE = "too-large"
"""The problem slug of a body over its limit, wherever it is refused (a service or the gateway)."""
TOO_LARGE_TITLE = "Payload Too Large"

log = logging.getLogger(__name__)


class ProblemError(Exception):
    """Raise from a handler to answer with a problem document."""

    def __init__(
        self,
        status: int,
        title: str,
        detail: str | None = None,
        *,
        slug: str | None = None,
        errors: list[ProblemFieldError] | None = None,
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(detail or title)
        self.status, self.title, self.detail, self.slug = status, title, detail, slug
        self.errors, self.headers = errors, headers or {}


def problem_response(problem: Problem, headers: dict[str, str] | None = None) -> JSONResponse:
    body = problem.model_dump(mode="json", exclude_none=True)
    return JSONResponse(body, status_code=problem.status, media_type=PROBLEM_JSON, headers=headers)


def json_pointer(loc: Sequence[str | int]) -> str:
    """RFC 6901 pointer for a pydantic error location, dropping the request part (body/query/path)."""
    parts = list(loc)
    if parts and parts[0] in ("body", "query", "path", "header"):
        parts = parts[1:]
    escaped = [str(p).replace("~", "~0").replace("/", "~1") for p in parts]
    return "/" + "/".join(escaped) if escaped else ""


def field_errors(errors: Sequence[Any]) -> list[ProblemFieldError]:
    out = []
    for err in errors:
        loc = [p if isinstance(p, int) else str(p) for p in err.get("loc", ())]
        out.append(
            ProblemFieldError(
                loc=loc, pointer=json_pointer(loc), msg=str(err.get("msg", "")), type=str(err.get("type", ""))
            )
        )
    return out


def validation_problem(errors: Sequence[Any], instance: str | None) -> Problem:
    fields = field_errors(errors)
    first = fields[0].pointer if fields else ""
    return Problem(
        type=PROBLEM_BASE + "validation",
        title="Request validation failed",
        status=422,
        detail=f"{len(fields)} invalid field(s); first at {first or '/'}: {fields[0].msg if fields else ''}",
        instance=instance,
        errors=fields,
    )


def install_problem_handlers(app: FastAPI) -> None:
    @app.exception_handler(ProblemError)
    async def _problem(request: Request, exc: ProblemError) -> JSONResponse:
        kind = PROBLEM_BASE + exc.slug if exc.slug else "about:blank"
        problem = Problem(
            type=kind,
            title=exc.title,
            status=exc.status,
            detail=exc.detail,
            instance=_instance(request),
            errors=exc.errors,
        )
        return problem_response(problem, exc.headers)

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        return problem_response(validation_problem(exc.errors(), _instance(request)))

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        slug = getattr(exc, "slug", None)
        problem = Problem(
            type=PROBLEM_BASE + slug if slug else "about:blank",
            title=_title(exc.status_code),
            status=exc.status_code,
            detail=str(exc.detail),
            instance=_instance(request),
        )
        return problem_response(problem, dict(exc.headers or {}))

    @app.exception_handler(redis.exceptions.ConnectionError)
    @app.exception_handler(redis.exceptions.TimeoutError)
    async def _store_down(request: Request, exc: Exception) -> JSONResponse:
        # Our own store being unreachable is not the client's fault, and not a crash either: retry later.
        log.warning("redis unavailable: %s", exc, extra={"path": request.url.path})
        problem = Problem(
            title="Service Unavailable",
            status=503,
            detail="the service's store (Redis) is unreachable; try again shortly",
            instance=_instance(request),
        )
        return problem_response(problem, {"Retry-After": "2"})

    @app.exception_handler(ValidationError)
    async def _derived_invalid(request: Request, exc: ValidationError) -> JSONResponse:
        # A document built from the request (a command from a CommandRequest, say) that does not validate:
        # the request asked for something impossible. Logged, because it may also be our bug.
        log.warning("derived document invalid: %s", exc, extra={"path": request.url.path})
        problem = validation_problem(exc.errors(), _instance(request))
        return problem_response(problem)

    @app.exception_handler(Exception)
    async def _crash(request: Request, exc: Exception) -> JSONResponse:
        log.exception("unhandled error", extra={"path": request.url.path})
        problem = Problem(
            title="Internal Server Error",
            status=500,
            detail="unexpected error; see service log",
            instance=_instance(request),
        )
        return problem_response(problem)


def _instance(request: Request) -> str:
    """The path the client used: behind the gateway or Caddy that includes the /api/<service> prefix."""
    return request.headers.get("x-forwarded-prefix", "").rstrip("/") + request.url.path


def _title(status: int) -> str:
    from http import HTTPStatus

    if status == 413:  # one name wherever a body is refused (Python's own varies by version)
        return TOO_LARGE_TITLE
    try:
        return HTTPStatus(status).phrase
    except ValueError:
        return "Error"


class BodyTooLargeError(StarletteHTTPException):
    """A request body that passed the limit while it streamed in (sent without a Content-Length)."""

    slug = TOO_LARGE

    def __init__(self, max_bytes: int) -> None:
        super().__init__(413, f"the body streamed past {max_bytes} bytes; at most {max_bytes} accepted")


class BodyLimit:
    """Refuse a request body over max_bytes with 413: at once when its Content-Length says so, and as soon
    as a body sent without one (chunked) grows past it. FastAPI reads a body before it checks the caller's
    token, so an unbounded one would let anyone fill the service's memory."""

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app, self.max_bytes = app, max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        length = Headers(scope=scope).get("content-length", "")
        if length.isdigit() and int(length) > self.max_bytes:
            problem = Problem(
                type=PROBLEM_BASE + TOO_LARGE,
                title=TOO_LARGE_TITLE,
                status=413,
                detail=f"{length} bytes declared; at most {self.max_bytes} accepted",
                instance=_instance(Request(scope)),
            )
            await problem_response(problem)(scope, receive, send)
            return
        seen = 0

        async def counted() -> Message:
            nonlocal seen
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > self.max_bytes:
                    raise BodyTooLargeError(self.max_bytes)  # FastAPI passes an HTTPException on unchanged
            return message

        await self.app(scope, counted, send)


def install_body_limit(app: FastAPI, max_bytes: int) -> None:
    """Refuse request bodies over max_bytes with 413 problem+json, declared or streamed (`BodyLimit`)."""
    app.add_middleware(BodyLimit, max_bytes=max_bytes)
