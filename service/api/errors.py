"""Every error leaves as RFC 9457 ``application/problem+json``, built here and only here.

A problem has a stable ``type`` (``/problems/<code>``, documented at that path), ``title``,
``status``, ``detail``, ``instance`` (the request path) and ``errors``: a list of
``{loc, msg, type}`` whose ``loc`` is the path of the offending value: a JSON path starting at
"body" (or ["query", "request", ...] for the JSON of that parameter), or ["header", name].
No response carries a stack trace or a server path.

Domain errors of the core (:class:`~service.core.RotationError`) name the core function's input
(``field``) and the batch position (``index``); :func:`domain_problem` places them in the request.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import Any

import orjson
import pydantic_core
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import Response
from pydantic import ValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException

from ..core import RotationError, errors

logger = logging.getLogger("service.errors")

Loc = tuple[str | int, ...]

PROBLEM_MEDIA_TYPE = "application/problem+json"
MAX_LISTED_ERRORS = 20
#: Longest key or value echoed in a problem: an unknown key can be megabytes long.
MAX_ECHOED = 64

# code -> (status, title, description): the registry of problem types served at /problems/<code>
PROBLEM_TYPES: dict[str, tuple[int, str, str]] = {
    "validation-error": (
        422,
        "Request does not match the schema",
        "A field is missing, unknown, of the wrong type, out of range, or a number is not a "
        "finite float64 (NaN, Infinity, 1e400, booleans and numeric strings are rejected). "
        "Each list is checked up to its first invalid item.",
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
    "no-ypr": (
        422,
        "Preset defines no yaw/pitch/roll",
        "A `ypr` rotation or output needs a preset whose engine names yaw, pitch and roll "
        "(directx, ros, unreal, babylon, ned; GET /v1/presets says what each means). Send "
        "Euler angles for the others.",
    ),
    "conflicting-handedness": (
        422,
        "handedness disagrees with axes",
        "`handedness` (`output_handedness`) is shorthand for the axes RUF (left) or RUB (right); "
        "given together with `axes` (`output_axes`) of the other handedness it contradicts "
        "them.",
    ),
    "angles-by-axis": (
        422,
        "Angles keyed by axis need a Tait–Bryan sequence",
        'Euler angles given as {"x", "y", "z"} name each axis once, so the sequence must turn '
        "about x, y and z once each (e.g. zxy); proper Euler sequences such as zxz take the "
        "angles as a list in sequence order.",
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
    "not-acceptable": (
        406,
        "No answer in the accepted media type",
        "The Accept header asks for a media type this answer cannot be given in, e.g. "
        "image/svg+xml (a picture of point paths) for a request without points. Accept "
        "application/json (or leave Accept out) for the JSON answer.",
    ),
    "cors-refused": (
        400,
        "CORS preflight refused",
        "A browser's preflight asked for an origin, method or header that the service does not "
        "allow (origins: ROTATION_CORS_ORIGINS).",
    ),
    "headers-too-large": (
        431,
        "Request headers too large",
        "Answered by the reverse proxy (deploy/nginx): a header line longer than 16 KB, or "
        "all of them longer than 64 KB.",
    ),
    "uri-too-long": (
        414,
        "URI too long",
        "Answered by the reverse proxy (deploy/nginx): a request line longer than 16 KB.",
    ),
    "upstream-unavailable": (
        502,
        "No replica answered",
        "Answered by the reverse proxy (deploy/nginx): no replica could be reached (502) or "
        "none answered in time (504); retry after Retry-After seconds.",
    ),
    "not-found": (404, "Not found", "No route at this path."),
    "method-not-allowed": (405, "Method not allowed", "See the Allow header."),
    "http-error": (400, "HTTP error", "The request could not be served as sent."),
    "internal-error": (500, "Internal error", "An unexpected server error; it has been logged."),
}
# Every domain error of the core is a 422 problem type.
for _cls in vars(errors).values():
    if isinstance(_cls, type) and issubclass(_cls, RotationError):
        PROBLEM_TYPES.setdefault(_cls.code, (422, _cls.title, (_cls.__doc__ or _cls.title).strip()))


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


def item(loc: Loc, msg: str, type_: str) -> dict[str, Any]:
    return {"loc": list(loc), "msg": msg, "type": type_}


def domain_problem(error: RotationError, loc: Loc) -> ApiError:
    """A core domain error, placed at the JSON path ``loc`` of the request."""
    return ApiError(error.code, error.message, [item(loc, error.message, error.code)])


#: Stands for a core error's batch index in a location given to :func:`sources`.
INDEX = "{index}"


@contextmanager
def sources(**paths: Loc) -> Iterator[None]:
    """Say where the inputs that core functions name came from, for the calls inside.

    A :class:`RotationError` whose ``field`` is one of ``paths`` is answered at that JSON path
    (with :data:`INDEX` replaced by the error's batch index); others go on to the route, which
    places them at the body field of the same name (``OperationRoute.locate``).
    """
    try:
        yield
    except RotationError as exc:
        path = paths.get(exc.field or "")
        if path is None:
            raise
        loc: Loc = ()
        for part in path:
            loc += exc.index if part == INDEX else (part,)
        raise domain_problem(exc, loc) from None


def limit_exceeded(loc: Loc, what: str, count: int, limit: int) -> ApiError:
    msg = f"{count} {what} exceed the limit of {limit} per request"
    return ApiError("limit-exceeded", msg, [item(loc, msg, "limit_exceeded")])


def check_count(count: int, limit: int, loc: Loc, what: str) -> None:
    """413 before any work when a request holds more items than the settings allow."""
    if count > limit:
        raise limit_exceeded(loc, what, count, limit)


# --- validation errors --------------------------------------------------------------------------

#: core-schema nodes that wrap one inner schema, and the key it is under
_WRAPPERS = {
    "default": "schema",
    "nullable": "schema",
    "model": "schema",
    "function-after": "schema",
    "function-before": "schema",
    "function-wrap": "schema",
    "json-or-python": "json_schema",
    "lax-or-strict": "strict_schema",
}


def json_path(loc: Sequence[str | int], schema: Mapping[str, Any]) -> Loc:
    """Turn a pydantic error location into a JSON path into the document that was validated.

    pydantic puts the tag of a discriminated union into locations: ``rotation.quaternion.w``
    for the ``w`` of a rotation tagged ``"quaternion"``, ``single.rotation`` when the body itself
    is such a union, and ``inertia.moments.0`` for a union of array shapes. A client wants the
    path of the value it sent (``rotation.w``), so the location is walked along the pydantic core
    ``schema`` that produced it, and every segment that names a choice of a tagged union is
    dropped. (The schema says exactly where tags occur; the document itself is never parsed a
    second time, which for a 100 MB body would cost gigabytes.)
    """
    definitions: dict[str, Any] = {}
    node: Mapping[str, Any] | None = schema
    path: list[str | int] = []
    for segment in loc:
        while node is not None:  # unwrap to the node the segment steps into
            kind = node.get("type")
            if kind == "definitions":
                definitions.update((d["ref"], d) for d in node["definitions"])
                node = node["schema"]
            elif kind == "definition-ref":
                node = definitions.get(node["schema_ref"])
            elif kind in _WRAPPERS:
                node = node[_WRAPPERS[kind]]
            else:
                break
        kind = node.get("type") if node is not None else None
        if node is not None and node.get("ref"):
            definitions.setdefault(node["ref"], node)
        if kind == "tagged-union" and segment in node["choices"]:  # type: ignore[index]
            node = node["choices"][segment]  # type: ignore[index]
            continue
        if kind == "union" and isinstance(segment, str):  # a choice's label, not a key
            node = None
            continue
        path.append(segment)
        if kind in ("model-fields", "typed-dict") and isinstance(segment, str):
            field = node["fields"].get(segment)  # type: ignore[index]
            node = field["schema"] if field else None
        elif kind == "list" and isinstance(segment, int):
            node = node["items_schema"]  # type: ignore[index]
        elif kind == "tuple" and isinstance(segment, int):
            items = node["items_schema"]  # type: ignore[index]
            node = items[min(segment, len(items) - 1)] if items else None
        else:
            node = None
    return tuple(path)


def _first_errors(exc: ValidationError) -> list[dict[str, Any]]:
    """The first :data:`MAX_LISTED_ERRORS` errors of ``exc`` without materialising the rest.

    Lists stop at their first bad item, but every unknown key of an object is an error of its
    own: a body of a few MB can hold 10⁵ of them. ``exc.errors()`` would build a Python dict per
    error (seconds of CPU and hundreds of MB); pydantic-core's JSON of the errors is written in
    Rust, and only its beginning is parsed here.
    """
    options: dict[str, Any] = {"include_url": False, "include_context": False}
    if exc.error_count() <= MAX_LISTED_ERRORS:
        return exc.errors(include_input=False, **options)  # type: ignore[return-value]
    text = exc.json(include_input=False, **options)
    size = 1 << 16
    while True:
        listed = pydantic_core.from_json(text[:size], allow_partial=True)
        complete = [e for e in listed if {"type", "loc", "msg"} <= e.keys()]
        if len(complete) >= MAX_LISTED_ERRORS or size >= len(text):
            return complete[:MAX_LISTED_ERRORS]
        size *= 4


def _echo(segment: str | int) -> str | int:
    if isinstance(segment, str) and len(segment) > MAX_ECHOED:
        return segment[:MAX_ECHOED] + f"… ({len(segment)} characters)"
    return segment


def from_validation_error(
    exc: ValidationError, schema: Mapping[str, Any], prefix: Loc = ("body",)
) -> ApiError:
    """422 for schema violations (400 for JSON that does not parse), at JSON paths into the
    document (the request body, or the JSON of the parameter that ``prefix`` names)."""
    count = exc.error_count()
    errors = _first_errors(exc)
    if any(e["type"] == "json_invalid" for e in errors):
        msg = errors[0]["msg"]
        return ApiError("malformed-json", msg, [item(prefix, msg, "json_invalid")])
    listed = [
        item((*prefix, *map(_echo, json_path(e["loc"], schema))), e["msg"], e["type"])
        for e in errors
    ]
    first = listed[0]
    where = ".".join(map(str, first["loc"]))
    detail = f"{count} invalid value(s); first at {where}: {first['msg']}"
    if count > len(listed):
        detail += f" (the first {len(listed)} are listed)"
    return ApiError("validation-error", detail, listed)


# --- answers --------------------------------------------------------------------------------------


def problem_response(problem: ApiError, instance: str) -> Response:
    title = PROBLEM_TYPES.get(problem.code, PROBLEM_TYPES["http-error"])[1]
    body = {
        "type": f"/problems/{problem.code}",
        "title": title,
        "status": problem.status,
        "detail": problem.detail,
        "instance": _echo(instance),  # a URL can be megabytes long
        "errors": problem.errors,
    }
    return Response(
        orjson.dumps(body),
        status_code=problem.status,
        media_type=PROBLEM_MEDIA_TYPE,
        headers=problem.headers,
    )


def install(app: FastAPI) -> None:
    """Register the handlers that turn every error into problem+json. (Unexpected exceptions
    are answered by the outermost middleware, ``observability.RequestContext``, so that even a
    500 carries its request id.)"""

    async def on_problem(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, ApiError)
        return problem_response(exc, request.url.path)

    async def on_rotation_error(request: Request, exc: Exception) -> Response:
        # A domain error that nothing placed (routes place theirs): point at the whole body.
        assert isinstance(exc, RotationError)
        return problem_response(domain_problem(exc, ("body",)), request.url.path)

    async def on_request_validation(request: Request, exc: Exception) -> Response:
        # FastAPI's own validation, for routes with parameters (GET /problems/{code})
        assert isinstance(exc, RequestValidationError)
        listed = [item(tuple(e["loc"]), e["msg"], e["type"]) for e in exc.errors()]
        detail = f"{len(listed)} invalid value(s)"
        return problem_response(ApiError("validation-error", detail, listed), request.url.path)

    async def on_http_error(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, StarletteHTTPException)
        code = {404: "not-found", 405: "method-not-allowed", 413: "limit-exceeded"}.get(
            exc.status_code, "http-error"
        )
        detail = str(exc.detail)
        path = request.url.path
        if code == "not-found" and len(path) > 1 and path.endswith("/"):
            detail += f"; paths have no trailing slash: {_echo(path.rstrip('/'))}"
        problem = ApiError(code, detail, status=exc.status_code, headers=exc.headers or None)
        return problem_response(problem, path)

    app.add_exception_handler(ApiError, on_problem)
    app.add_exception_handler(RotationError, on_rotation_error)
    app.add_exception_handler(RequestValidationError, on_request_validation)
    app.add_exception_handler(StarletteHTTPException, on_http_error)
