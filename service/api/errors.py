"""Every error leaves as RFC 9457 ``application/problem+json``, built here and only here.

A problem has a stable ``type`` (``/problems/<code>``, documented at that path), ``title``,
``status``, ``detail``, ``instance`` (the request path) and ``errors``: a list of
``{loc, msg, type}`` whose ``loc`` is the path of the offending value: a JSON path starting at
"body", or ["header", name] for a header.
No response carries a stack trace or a server path.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from typing import Any

import orjson
import pydantic_core
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import Response
from pydantic import ValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException

from .. import core  # noqa: F401 - defines every RotationError subclass before the loop below
from ..core.errors import RotationError

logger = logging.getLogger("service.errors")

Loc = tuple[str | int, ...]

PROBLEM_MEDIA_TYPE = "application/problem+json"
MAX_LISTED_ERRORS = 20

# code -> (status, title, description): the registry of problem types served at /problems/<code>
PROBLEM_TYPES: dict[str, tuple[int, str, str]] = {
    "validation-error": (
        422,
        "Request does not match the schema",
        "A field is missing, unknown, of the wrong type, out of range, or a number is not a "
        "finite float64 (NaN, Infinity, 1e400, booleans and numeric strings are rejected).",
    ),
    "malformed-json": (400, "Malformed JSON", "The body is empty, truncated or not JSON."),
    "unsupported-media-type": (
        415,
        "Unsupported media type",
        "Send the request body as application/json (operations with points also take "
        "application/x-npy or application/octet-stream); Accept-Post lists them.",
    ),
    "limit-exceeded": (
        413,
        "Request exceeds a limit",
        "Too many rotations, points, frames or steps for one request; split it, or raise the "
        "server's ROTATION_MAX_* setting.",
    ),
    "missing-request-fields": (
        422,
        "Binary body without its request fields",
        "A binary points body needs the rest of the request as a JSON object in the `request` "
        "query parameter (which the OpenAPI schema can only mark optional, since JSON bodies "
        "carry everything themselves).",
    ),
    "invalid-array": (
        422,
        "Binary array not usable",
        "A binary points body is not an (n, 3) float64 .npy array, or raw float64 whose length "
        "is not a multiple of 24 bytes, or is truncated.",
    ),
    "non-finite-result": (
        422,
        "Result is not finite",
        "The inputs are finite but the result overflows float64 (e.g. points near 1e308).",
    ),
    "body-too-large": (
        413,
        "Request body too large",
        "The body exceeds ROTATION_MAX_BODY_BYTES; it was refused before being parsed.",
    ),
    "request-timeout": (
        408,
        "Request body too slow",
        "The client did not send its whole body within ROTATION_BODY_TIMEOUT seconds.",
    ),
    "unauthorized": (
        401,
        "API key missing or not valid",
        "Send one of the configured keys in the X-API-Key header.",
    ),
    "overloaded": (
        503,
        "Server busy",
        "Too many requests in flight on this worker; retry after Retry-After seconds.",
    ),
    "not-found": (404, "Not found", "No route at this path."),
    "method-not-allowed": (405, "Method not allowed", "See the Allow header."),
    "http-error": (400, "HTTP error", "The request could not be served as sent."),
    "internal-error": (500, "Internal error", "An unexpected server error; it has been logged."),
}
# Every domain error of the core is a 422 problem type (importing service.core defines them all).
_domain: list[type[RotationError]] = [RotationError]
while _domain:
    _cls = _domain.pop()
    PROBLEM_TYPES.setdefault(_cls.code, (422, _cls.title, (_cls.__doc__ or _cls.title).strip()))
    _domain.extend(_cls.__subclasses__())


class ApiError(Exception):
    """An error answer: raised anywhere in a request, rendered by :func:`install`."""

    def __init__(
        self,
        code: str,
        detail: str,
        errors: Sequence[Mapping[str, Any]] = (),
        *,
        status: int | None = None,
        headers: Mapping[str, str] | None = None,
    ) -> None:
        super().__init__(detail)
        self.code = code
        self.status = status if status is not None else PROBLEM_TYPES[code][0]
        self.detail = detail
        self.errors = list(errors)
        self.headers = dict(headers or {})


def located(error: RotationError, loc: Loc) -> ApiError:
    """A core domain error, placed at the JSON path ``loc`` of the request."""
    return ApiError(error.code, error.message, [item(loc, error.message, error.code)])


def item(loc: Loc, msg: str, type_: str) -> dict[str, Any]:
    return {"loc": list(loc), "msg": msg, "type": type_}


def limit_exceeded(loc: Loc, what: str, count: int, limit: int) -> ApiError:
    msg = f"{count} {what} exceed the limit of {limit} per request"
    return ApiError("limit-exceeded", msg, [item(loc, msg, "limit_exceeded")])


def _json_path(loc: Sequence[str | int], document: Any, root_tags: frozenset[str]) -> Loc:
    """Turn a pydantic error location into a JSON path into ``document``.

    pydantic inserts the tag of a discriminated union into locations: ``rotation.quaternion.w``
    for the ``w`` of a rotation tagged ``"quaternion"``, and ``single.rotation`` when the body
    itself is such a union. A client wants the path of the value it sent (``rotation.w``). So a
    leading segment in ``root_tags`` is dropped, and inside an object a segment equal to the
    object's own ``type`` is its tag (at most one per object). A string segment where the
    document has a list is the tag of a union of array shapes (e.g. ``moments`` or ``tensor``
    for an inertia given as [I1, I2, I3] or as a 3x3 tensor).
    """
    if loc and loc[0] in root_tags:
        loc = loc[1:]
    path: list[str | int] = []
    node = document
    tag_skipped = False
    for part in loc:
        if isinstance(node, dict) and isinstance(part, str):
            if not tag_skipped and node.get("type") == part:
                tag_skipped = True
                continue
            node = node.get(part)
        elif isinstance(node, list) and isinstance(part, str):
            continue
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            node = node[part]
        else:
            node = None
        path.append(part)
        tag_skipped = False
    return tuple(path)


def from_validation_error(
    exc: ValidationError,
    body: bytes,
    root_tags: frozenset[str] = frozenset(),
    prefix: Loc = ("body",),
) -> ApiError:
    """422 for schema violations (400 for JSON that does not parse), at JSON paths into
    ``body`` (the request body, or the JSON of the parameter that ``prefix`` names)."""
    errors = exc.errors(include_url=False, include_input=False, include_context=False)
    if any(e["type"] == "json_invalid" for e in errors):
        msg = errors[0]["msg"]
        return ApiError("malformed-json", msg, [item(prefix, msg, "json_invalid")])
    try:
        document = pydantic_core.from_json(body, allow_inf_nan=True)
    except ValueError:
        document = None
    listed = [
        item((*prefix, *_json_path(e["loc"], document, root_tags)), e["msg"], e["type"])
        for e in errors[:MAX_LISTED_ERRORS]
    ]
    first = listed[0]
    where = ".".join(map(str, first["loc"]))
    detail = f"{len(errors)} invalid value(s); first at {where}: {first['msg']}"
    if len(errors) > MAX_LISTED_ERRORS:
        detail += f" (the first {MAX_LISTED_ERRORS} are listed)"
    return ApiError("validation-error", detail, listed)


def problem_response(problem: ApiError, instance: str) -> Response:
    title = PROBLEM_TYPES.get(problem.code, PROBLEM_TYPES["http-error"])[1]
    body = {
        "type": f"/problems/{problem.code}",
        "title": title,
        "status": problem.status,
        "detail": problem.detail,
        "instance": instance,
        "errors": problem.errors,
    }
    return Response(
        orjson.dumps(body),
        status_code=problem.status,
        media_type=PROBLEM_MEDIA_TYPE,
        headers=problem.headers,
    )


def install(app: FastAPI) -> None:
    """Register the handlers that turn every error into problem+json."""

    async def on_problem(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, ApiError)
        return problem_response(exc, request.url.path)

    async def on_rotation_error(request: Request, exc: Exception) -> Response:
        # A domain error that a route did not place: point at the whole body.
        assert isinstance(exc, RotationError)
        return problem_response(located(exc, ("body",)), request.url.path)

    async def on_request_validation(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, RequestValidationError)
        listed = [item(tuple(e["loc"]), e["msg"], e["type"]) for e in exc.errors()]
        detail = f"{len(listed)} invalid value(s)"
        return problem_response(ApiError("validation-error", detail, listed), request.url.path)

    async def on_http_error(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, StarletteHTTPException)
        code = {404: "not-found", 405: "method-not-allowed", 413: "limit-exceeded"}.get(
            exc.status_code, "http-error"
        )
        problem = ApiError(
            code, str(exc.detail), status=exc.status_code, headers=exc.headers or None
        )
        return problem_response(problem, request.url.path)

    async def on_unexpected(request: Request, exc: Exception) -> Response:
        logger.exception("unhandled error on %s %s", request.method, request.url.path)
        problem = ApiError("internal-error", "The server failed to answer this request.")
        return problem_response(problem, request.url.path)

    app.add_exception_handler(ApiError, on_problem)
    app.add_exception_handler(RotationError, on_rotation_error)
    app.add_exception_handler(RequestValidationError, on_request_validation)
    app.add_exception_handler(StarletteHTTPException, on_http_error)
    app.add_exception_handler(Exception, on_unexpected)
