"""JSON routes answered whole in the worker process: the event loop reads the body's bytes and writes the
answer's, and nothing between (parsing, validating, computing, serialising) runs on it.

For a route whose body holds thousands of items (a fleet-sized assignment): FastAPI would parse and
validate it, and encode the answer, on the event loop, tens of milliseconds each on a busy small machine,
and the garbage those models leave triggers full collections that pause the loop as long again. A `hold`
sent meanwhile would wait behind all of it.

FastAPI documents a body only from a parsed parameter, so such a route names its body with
`json_body(model)` and the app adds the model to its components with `document_models`.
"""

from __future__ import annotations

import contextlib
from collections.abc import AsyncIterator, Callable
from concurrent.futures import Future
from typing import Any, TypeVar

from fastapi import FastAPI, Request, Response
from fastapi.exceptions import RequestValidationError
from pydantic import BaseModel, ValidationError

from wow_kit.app import ServiceHook
from wow_kit.context import ServiceContext
from wow_kit.heavy import run_apart, warm_apart
from wow_kit.problems import ProblemError

M = TypeVar("M", bound=BaseModel)
_REF = "#/components/schemas/{model}"
MAX_WAITING = 4
"""Requests the routes may have in the worker, running or queued, before the next is turned away (503):
any reader may call such a route, and a queue without a bound would let one hold the worker, and the
service's own work behind it (the show flow's assignment), for as long as it kept sending."""


class _Waiting:
    count = 0


class BodyInvalidError(Exception):
    """The body did not validate. Its errors are as FastAPI lists a body's (under "body"), JSON-safe so
    that they cross back from the worker process."""

    def __init__(self, errors: list[dict[str, Any]]) -> None:
        super().__init__(errors)
        self.errors = errors


def answer_json(fn: Callable[[M], BaseModel], model: type[M], raw: bytes) -> bytes:
    """In the worker: raw JSON → `model` → fn → the answer's JSON."""
    try:
        body = model.model_validate_json(raw)
    except ValidationError as exc:
        raise BodyInvalidError(
            [
                {"loc": ["body", *e["loc"]], "msg": e["msg"], "type": e["type"]}
                for e in exc.errors(include_url=False, include_context=False, include_input=False)
            ]
        ) from None
    return fn(body).model_dump_json().encode()


async def answer_apart(request: Request, model: type[M], fn: Callable[[M], BaseModel]) -> Response:
    """The route's whole answer, computed in the worker process; an invalid body is the usual 422."""
    if _Waiting.count >= MAX_WAITING:
        detail = f"{_Waiting.count} such requests are already waiting; try again"
        raise ProblemError(503, "Busy", detail, headers={"Retry-After": "2"})
    _Waiting.count += 1
    try:
        raw = await request.body()
        answer = await run_apart(answer_json, fn, model, raw)
    except BodyInvalidError as exc:
        raise RequestValidationError(exc.errors) from None
    finally:
        _Waiting.count -= 1
    return Response(answer, media_type="application/json")


def warm_hook(module: str) -> ServiceHook:
    """Start the worker process with the service, importing `module` (the routes' work), and hold /readyz
    until it is up, so that the first big request waits for neither."""

    @contextlib.asynccontextmanager
    async def hook(ctx: ServiceContext) -> AsyncIterator[None]:
        up = warm_apart(module)
        ctx.ready_checks[f"worker ({module})"] = lambda: _worker_state(up)
        yield

    return hook


def _worker_state(up: Future[None]) -> tuple[bool, str | None]:
    if not up.done():
        return False, "the worker process is starting"
    failed = up.exception()
    return failed is None, None if failed is None else f"the worker process failed to start: {failed!r}"


def json_body(model: type[BaseModel]) -> dict[str, Any]:
    """The route's `openapi_extra` and `responses`: its JSON body is `model`, and a bad one gets a 422."""
    body = {"application/json": {"schema": {"$ref": _REF.format(model=model.__name__)}}}
    invalid = {"application/json": {"schema": {"$ref": _REF.format(model="HTTPValidationError")}}}
    return {
        "openapi_extra": {"requestBody": {"content": body, "required": True}},
        "responses": {422: {"description": "Validation Error", "content": invalid}},
    }


def document_models(app: FastAPI, *models: type[BaseModel]) -> None:
    """Add `models` (and the models they hold) to the app's OpenAPI components, where FastAPI would have put
    them had a route parsed them."""
    build = app.openapi

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            doc = build()
            schemas = doc.setdefault("components", {}).setdefault("schemas", {})
            for model in models:
                schema = model.model_json_schema(ref_template=_REF)
                schemas.update(schema.pop("$defs", {}))
                schemas[model.__name__] = schema
            app.openapi_schema = doc
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
