"""How an operation is served: read, validate, compute, encode with orjson (or binary).

:func:`operation` turns a plain function ``handler(body, settings) -> dict`` into a route. The
endpoint it registers is ``async def``. A small request is computed inline, without a thread-pool
hop: measured on 2-core machines that serves 40-50 % more small requests than a ``def`` endpoint,
and it is safe because settings bound the work of every request (checked before the work starts).

The exception, and where it is decided: the work goes to the thread pool
(``run_in_threadpool``) when the body is larger than ``ROTATION_INLINE_MAX_BYTES`` (default
256 KiB, about 4,000 points or 7,000 rotations; /v1/convert sets 16 KiB for itself, since every
rotation costs ~20 µs to render in all forms), or when the operation's ``offload`` rule says the
parsed request asks for much work: a 100-byte request can ask for 100,000 frames (/v1/trajectory,
/v1/motion, /v1/integrate, /v1/rigid-body, /v1/slerp, /v1/keyframes; each route states its rule).
Such work takes from ten milliseconds to seconds, and inline it would stall every other request on
the event loop meanwhile. The hop itself is cheap (~0.1 ms), but measured end to end a 60 KB
rotate took 3.3 ms offloaded against 2.1 ms inline (GIL hand-offs while the worker thread
parses), so small requests stay inline. NumPy releases the GIL in its large loops; the parsers
and pure-Python loops do not, but the event loop still gets the GIL every few milliseconds, so
small requests keep being served meanwhile.

The JSON body is validated by pydantic's Rust parser straight from bytes (``validate_json``):
about twice as fast as FastAPI's default ``json.loads`` + validation, precise about where an
error is, and measured less sensitive to Python's garbage collector than orjson + NumPy
(1,000,000 points: 670 ms against 1,126 ms with the collector on). The response is encoded once
by orjson, NumPy arrays included. orjson writes a non-finite float as ``null``; no response of
this API contains ``null``, so one in the output means a result overflowed, and the request gets
a 422 instead of a silent ``null``.

Operations registered with ``binary=`` also take and give their points as binary arrays (see
:mod:`service.api.arrays`).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar, get_args

import numpy as np
import orjson
import pydantic_core
from fastapi import APIRouter, Request
from fastapi.responses import Response
from pydantic import Tag, TypeAdapter, ValidationError
from starlette.concurrency import run_in_threadpool
from starlette.routing import Route
from starlette.types import Receive, Scope, Send

from ..config import Settings
from . import arrays
from .errors import ApiError, from_validation_error, item, limit_exceeded

Body = TypeVar("Body")
Handler = Callable[[Any, Settings], dict[str, Any]]

JSON_MEDIA_TYPE = "application/json"


@dataclass(frozen=True)
class Binary:
    """An operation whose request ``points`` may arrive as a binary array, and whose result
    points (``result(payload)``, an array of ``shape``) may be answered as one. ``example`` is
    a curl command for the OpenAPI description."""

    result: Callable[[dict[str, Any]], Any]
    example: str
    shape: str = "shape (n, 3)"


@dataclass(frozen=True)
class OperationDoc:
    """What the OpenAPI document says about an operation (see :mod:`service.api.openapi`)."""

    path: str
    summary: str
    description: str
    tags: list[str]
    request: Any
    response: Any
    examples: dict[str, Any]
    errors: tuple[int, ...]
    binary: Binary | None = None


#: operationId -> documentation; read when the OpenAPI document is built
DOCS: dict[str, OperationDoc] = {}

#: statuses every JSON operation can answer with a problem
JSON_ERRORS = (400, 413, 415, 422)


def binary_example(path: str, request: str) -> str:
    """The curl command that sends points.npy to ``path`` and saves the answer as out.npy."""
    return (
        f"curl -s http://127.0.0.1:8000{path} -H 'content-type: application/x-npy' "
        f"-H 'accept: application/x-npy' --url-query 'request={request}' "
        "--data-binary @points.npy -o out.npy"
    )


def union_tags(annotation: Any) -> frozenset[str]:
    """The Tag values of an ``Annotated[A | B, Discriminator(...)]`` request type, else none."""
    tags: set[str] = set()
    for arg in get_args(annotation):
        for member in get_args(arg):
            tags.update(m.tag for m in getattr(member, "__metadata__", ()) if isinstance(m, Tag))
    return frozenset(tags)


def _media(content_type: str) -> str:
    return content_type.split(";", 1)[0].strip().lower()


def _is_json(media: str) -> bool:
    return media == JSON_MEDIA_TYPE or (
        media.startswith("application/") and media.endswith("+json")
    )


def parse_json(
    body: bytes, adapter: TypeAdapter[Body], root_tags: frozenset[str], max_tokens: int
) -> Body:
    """Validate a JSON body against ``adapter``; 400/422 problems located at JSON paths.
    ``root_tags`` are the tags of the body's own union, if it is one (see errors._json_path).
    A body with more than ``max_tokens`` commas, brackets and braces is refused unparsed."""
    if not body.strip():
        msg = "the request body is empty; send a JSON object"
        raise ApiError("malformed-json", msg, [item(("body",), msg, "json_invalid")])
    tokens = body.count(b",") + body.count(b"[") + body.count(b"{")  # C-speed scans
    if tokens > max_tokens:
        raise limit_exceeded(("body",), "JSON values and containers", tokens, max_tokens)
    try:
        return adapter.validate_json(body, strict=True)
    except ValidationError as exc:
        raise from_validation_error(exc, body, root_tags) from None


def parse_binary(body: bytes, media: str, request: str | None, adapter: TypeAdapter[Body]) -> Body:
    """A request whose points are the binary body and whose other fields are the JSON object in
    the ``request`` query parameter (which must not hold ``points``)."""
    points = arrays.decode(body, media)
    if request is None:
        msg = "with a binary body, send the other fields as a JSON object in the query "
        msg += "parameter `request`"
        raise ApiError("missing-request-fields", msg, [item(QUERY_LOC, msg, "missing")])
    parsed = parse_fields(request, adapter)
    parsed._arrays["points"] = points  # type: ignore[attr-defined]
    return parsed


QUERY_LOC = ("query", "request")


def parse_fields(request: str, adapter: TypeAdapter[Body]) -> Body:
    """The ``request`` query parameter: a JSON object of every field but ``points``."""
    loc = QUERY_LOC
    try:  # as tolerant as the body parser: NaN or 1e400 are then 422s located by the schema
        fields = pydantic_core.from_json(request, allow_inf_nan=True)
    except ValueError as exc:
        msg = f"the `request` query parameter is not JSON: {exc}"
        raise ApiError("malformed-json", msg, [item(loc, msg, "json_invalid")]) from None
    if not isinstance(fields, dict) or "points" in fields:
        msg = "`request` must be a JSON object without `points` (they are the binary body)"
        raise ApiError("validation-error", msg, [item(loc, msg, "model_type")])
    try:  # re-encoded by the stdlib, which keeps NaN and Infinity for the schema to reject
        parsed = adapter.validate_json(json.dumps({**fields, "points": []}), strict=True)
    except ValidationError as exc:
        problem = from_validation_error(exc, request.encode(), prefix=loc)
        raise problem from None
    return parsed


def _contiguous(value: Any) -> Any:
    """orjson serialises C-contiguous arrays only; views (transposes, slices) are copied."""
    if isinstance(value, np.ndarray):
        return np.ascontiguousarray(value)
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def encode(payload: dict[str, Any]) -> bytes:
    """orjson bytes of a response payload; 422 if any number in it is not finite."""
    data = orjson.dumps(payload, default=_contiguous, option=orjson.OPT_SERIALIZE_NUMPY)
    if b"null" in data:
        raise non_finite_result()
    return data


def non_finite_result() -> ApiError:
    msg = "the result is not finite in float64 (overflow); use smaller inputs"
    return ApiError("non-finite-result", msg, [item(("body",), msg, "non_finite_result")])


class OperationRoute(Route):
    """A Starlette route that records itself in the scope, as FastAPI's routes do, so that the
    access log and metrics name it by its template (see observability._route_template)."""

    async def handle(self, scope: Scope, receive: Receive, send: Send) -> None:
        scope["route"] = self
        await super().handle(scope, receive, send)


def operation(
    router: APIRouter,
    path: str,
    *,
    request: Any,
    response: Any,
    summary: str,
    description: str,
    examples: dict[str, Any],
    errors: tuple[int, ...] = JSON_ERRORS,
    offload: bool | Callable[[Any], bool] = False,
    binary: Binary | None = None,
    inline_max_bytes: int | None = None,
) -> Callable[[Handler], Handler]:
    """Register ``handler(body, settings) -> payload`` as ``POST path`` (see the module doc).

    ``offload`` runs the work in the thread pool: always (True), or when ``offload(body)`` says
    the parsed request asks for much work (a small body can ask for 100,000 frames);
    ``inline_max_bytes`` lowers the body size above which it always does; ``binary`` lets the
    points travel as binary arrays.
    """
    adapter: TypeAdapter[Any] = TypeAdapter(request)
    root_tags = union_tags(request)
    accepted = (JSON_MEDIA_TYPE, *arrays.BINARY_TYPES) if binary else (JSON_MEDIA_TYPE,)

    def register(handler: Handler) -> Handler:
        def parse(raw: bytes, media: str, query: str | None, settings: Settings) -> Any:
            if media in arrays.BINARY_TYPES:
                return parse_binary(raw, media, query, adapter)
            body = parse_json(raw, adapter, root_tags, settings.max_json_tokens)
            if query is not None:  # only used with binary bodies, but never wrong
                parse_fields(query, adapter)
            return body

        def respond(
            body: Any, answer: str | None, settings: Settings
        ) -> tuple[bytes, str, dict[str, str]]:
            # NumPy overflow is caught by the encoders; a warning per request would be noise.
            with np.errstate(all="ignore"):
                payload = handler(body, settings)
            if answer is None or binary is None:
                return encode(payload), JSON_MEDIA_TYPE, {}
            points = binary.result(payload)
            if not np.isfinite(points).all():
                raise non_finite_result()
            headers = {"X-Conventions": orjson.dumps(payload.get("conventions", {})).decode()}
            return arrays.encode(points, answer), answer, headers

        async def endpoint(http: Request) -> Response:
            media = _media(http.headers.get("content-type", ""))
            if not (_is_json(media) or media in accepted):
                msg = f"expected Content-Type {' or '.join(accepted)}, got {media or 'none'!r}"
                raise ApiError(
                    "unsupported-media-type",
                    msg,
                    [item(("header", "content-type"), msg, "unsupported_media_type")],
                    headers={"Accept-Post": ", ".join(accepted)},
                )
            raw = await http.body()
            settings: Settings = http.app.state.settings
            answer = arrays.negotiate(http.headers.get("accept", "")) if binary else None
            query = http.query_params.get("request") if binary else None
            limit = min(settings.inline_max_bytes, inline_max_bytes or settings.inline_max_bytes)
            if offload is True or len(raw) > limit:

                def work() -> tuple[bytes, str, dict[str, str]]:
                    return respond(parse(raw, media, query, settings), answer, settings)

                data, media_out, headers = await run_in_threadpool(work)
            else:
                body = parse(raw, media, query, settings)
                if offload and offload(body):
                    data, media_out, headers = await run_in_threadpool(
                        respond, body, answer, settings
                    )
                else:
                    data, media_out, headers = respond(body, answer, settings)
            return Response(data, media_type=media_out, headers=headers)

        endpoint.__name__ = handler.__name__
        endpoint.__doc__ = handler.__doc__
        # A plain Starlette route: the endpoint reads its own body, so FastAPI's per-request
        # dependency solving would only cost time (~30 µs, a tenth of a small request); the
        # OpenAPI document is built from DOCS instead (service.api.openapi).
        full_path = router.prefix + path
        router.routes.append(
            OperationRoute(full_path, endpoint, methods=["POST"], name=handler.__name__)
        )
        DOCS[handler.__name__] = OperationDoc(
            full_path,
            summary,
            description,
            [str(tag) for tag in router.tags],
            request,
            response,
            examples,
            errors,
            binary,
        )
        return handler

    return register
