"""How a JSON operation is served: read, validate, compute inline, encode with orjson.

:func:`operation` turns a plain function ``handler(body, settings) -> dict`` into a route. The
endpoint it registers is ``async def`` and calls the handler inline, without a thread-pool hop:
measured on 2-core machines that serves 40-50 % more small requests than a ``def`` endpoint, and
it is safe because settings bound the work of every request (checked before the work starts).

The body is validated by pydantic's Rust JSON parser straight from bytes (``validate_json``), about
twice as fast as FastAPI's default ``json.loads`` + validation, and precise about where an error
is. The response is encoded once by orjson, NumPy arrays included, without ``jsonable_encoder``.
orjson writes a non-finite float as ``null``; no response of this API contains ``null``, so one in
the output means a result overflowed, and the request gets a 422 instead of a silent ``null``.

An operation registered with ``offload=True`` is the exception: its handler and the encoding run
in the thread pool (``run_in_threadpool``), because at its limits it legitimately takes far
longer than 50 ms (the /v1/trajectory, /v1/motion, /v1/integrate and /v1/rigid-body family:
a sequential integrator loop, or rendering up to 100,000 frames) and would otherwise stall
every other request on the event loop meanwhile. The hop costs about 90 µs per request.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar, get_args

import numpy as np
import orjson
from fastapi import APIRouter, Request
from fastapi.responses import Response
from pydantic import Tag, TypeAdapter, ValidationError
from starlette.concurrency import run_in_threadpool

from ..config import Settings
from .errors import ApiError, from_validation_error, item

Body = TypeVar("Body")
Handler = Callable[[Any, Settings], dict[str, Any]]

JSON_MEDIA_TYPE = "application/json"


@dataclass(frozen=True)
class OperationDoc:
    """What the OpenAPI document says about an operation (see :mod:`service.api.openapi`)."""

    request: Any
    response: Any
    examples: dict[str, Any]
    errors: tuple[int, ...]


#: operationId -> documentation; read when the OpenAPI document is built
DOCS: dict[str, OperationDoc] = {}

#: statuses every JSON operation can answer with a problem
JSON_ERRORS = (400, 413, 415, 422)


def union_tags(annotation: Any) -> frozenset[str]:
    """The Tag values of an ``Annotated[A | B, Discriminator(...)]`` request type, else none."""
    tags: set[str] = set()
    for arg in get_args(annotation):
        for member in get_args(arg):
            tags.update(m.tag for m in getattr(member, "__metadata__", ()) if isinstance(m, Tag))
    return frozenset(tags)


def _is_json(content_type: str) -> bool:
    media = content_type.split(";", 1)[0].strip().lower()
    return media == JSON_MEDIA_TYPE or (
        media.startswith("application/") and media.endswith("+json")
    )


async def read_json(
    request: Request, adapter: TypeAdapter[Body], root_tags: frozenset[str] = frozenset()
) -> Body:
    """Validate the request body against ``adapter``; problems for every way it can be wrong.
    ``root_tags`` are the tags of the body's own union, if it is one (see errors._json_path)."""
    content_type = request.headers.get("content-type", "")
    if not _is_json(content_type):
        msg = f"expected Content-Type application/json, got {content_type or 'none'!r}"
        raise ApiError(
            "unsupported-media-type",
            msg,
            [item(("header", "content-type"), msg, "unsupported_media_type")],
            headers={"Accept-Post": JSON_MEDIA_TYPE},
        )
    body = await request.body()
    if not body.strip():
        msg = "the request body is empty; send a JSON object"
        raise ApiError("malformed-json", msg, [item(("body",), msg, "json_invalid")])
    try:
        return adapter.validate_json(body, strict=True)
    except ValidationError as exc:
        raise from_validation_error(exc, body, root_tags) from None


def encode(payload: dict[str, Any]) -> bytes:
    """orjson bytes of a response payload; 422 if any number in it is not finite."""
    data = orjson.dumps(payload, option=orjson.OPT_SERIALIZE_NUMPY)
    if b"null" in data:
        msg = "the result is not finite in float64 (overflow); use smaller inputs"
        raise ApiError("non-finite-result", msg, [item(("body",), msg, "non_finite_result")])
    return data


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
    offload: bool = False,
) -> Callable[[Handler], Handler]:
    """Register ``handler(body, settings) -> payload`` as ``POST path`` (see the module doc).

    ``offload=True`` runs the handler and the encoding in the thread pool instead of inline.
    """
    adapter: TypeAdapter[Any] = TypeAdapter(request)
    root_tags = union_tags(request)

    def register(handler: Handler) -> Handler:
        def respond(body: Any, settings: Settings) -> bytes:
            # NumPy overflow is caught by encode(); a warning per request would only be noise.
            with np.errstate(all="ignore"):
                return encode(handler(body, settings))

        async def endpoint(http: Request) -> Response:
            body = await read_json(http, adapter, root_tags)
            settings = http.app.state.settings
            if offload:
                data = await run_in_threadpool(respond, body, settings)
            else:
                data = respond(body, settings)
            return Response(data, media_type=JSON_MEDIA_TYPE)

        endpoint.__name__ = handler.__name__
        endpoint.__doc__ = handler.__doc__
        router.add_api_route(
            path,
            endpoint,
            methods=["POST"],
            operation_id=handler.__name__,
            summary=summary,
            description=description,
        )
        DOCS[handler.__name__] = OperationDoc(request, response, examples, errors)
        return handler

    return register
