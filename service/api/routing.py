"""How an operation is served: FastAPI routes whose request path is made for this service.

Operations are ordinary FastAPI routes on routers built with ``route_class=OperationRoute``:
``@router.post(...)`` with typed handlers, ``include_router``, and an OpenAPI document that
FastAPI generates from the handlers' types (the body model, the ``TypedDict`` they return,
``responses=`` and ``Body(openapi_examples=...)``). A handler reads

    @router.post("/rotate", summary=..., description=..., responses=PROBLEMS)
    @serving(binary=POINTS)
    def rotate(body: Annotated[RotateRequest, Body(...)], settings: AppSettings) -> RotateResponse:
        conv = resolve(body)                      # conventions: request -> core frame
        q = conv.rotation(body.rotation, ("body", "rotation"), settings)
        return {"points": conv.points_out(quaternion.apply(q, conv.points(body.points))), ...}

:class:`OperationRoute` overrides FastAPI's documented hook, ``get_route_handler()``, with a
request handler that keeps what was measured to matter:

- The JSON body is validated by pydantic's Rust parser straight from bytes (``validate_json``):
  about twice as fast as ``json.loads`` + validation, and exact about where an error is.
- No per-request dependency solving (~30 µs, a tenth of a small request): a handler takes the
  body and, through :data:`AppSettings`, the settings; the route checks at start-up that it asks
  for nothing else.
- The answer is encoded once by orjson, NumPy arrays included. Non-finite results never reach
  it: the conventions object that renders every number refuses them (422 non-finite-result).
- ``def`` handlers are called inline on the event loop for small requests and in the thread
  pool for large ones (see :class:`Serving`), instead of FastAPI's "always in the thread pool":
  measured on 2-core machines, inline NumPy work serves 40-50 % more small requests, and it is
  safe because settings bound the work of every request, checked before the work starts.
- Operations with :class:`Binary` also take and give an array as a binary body, and those with
  a :class:`Rendering` answer in its media type (e.g. an SVG picture) when ``Accept`` asks.
- Domain errors of the core are placed in the request by one rule (:meth:`OperationRoute.locate`)
  unless the handler says where an input came from (:func:`~service.api.errors.sources`).
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Coroutine
from dataclasses import dataclass
from typing import Annotated, Any, TypeVar
from urllib.parse import unquote_plus

import numpy as np
import orjson
from fastapi import Depends, Request
from fastapi.responses import Response
from fastapi.routing import APIRoute
from pydantic import BaseModel, Field, TypeAdapter, ValidationError, create_model
from starlette.concurrency import run_in_threadpool
from starlette.requests import ClientDisconnect
from starlette.routing import Match
from starlette.types import Scope

from ..config import Settings
from ..core import Array, RotationError
from . import arrays
from .errors import ApiError, Loc, domain_problem, from_validation_error, item, limit_exceeded

JSON_MEDIA_TYPE = "application/json"
QUERY_LOC: Loc = ("query", "request")


def app_settings(request: Request) -> Settings:
    """The application's settings (a FastAPI dependency, resolved once per route, not per
    request, by :class:`OperationRoute`)."""
    settings: Settings = request.app.state.settings
    return settings


AppSettings = Annotated[Settings, Depends(app_settings)]


@dataclass(frozen=True)
class Binary:
    """An operation whose request field ``field`` may arrive as the binary body, an
    (n, ``columns``) float64 array, and whose answer may be one array, ``result(payload)``.

    ``answer``, if given, is called instead of the handler (with the same arguments) when the
    client asks for a binary answer, and ``result`` reads the array from what it returns: an
    operation whose JSON answer is not a plain array of numbers builds the array directly
    rather than rendering JSON values first."""

    result: Callable[[Any], Array]
    example: str  #: a curl command, for the description
    shape: str = "shape (n, 3)"  #: of the answer, for the description
    field: str = "points"
    columns: int = 3
    items: str = "the points"  #: what the binary body holds, for the description
    row: str = "x y z per point"  #: the columns of one row, for the description
    answer: Callable[..., Any] | None = None


def binary_example(path: str, request: str) -> str:
    """The curl command that sends points.npy to ``path`` and saves the answer as out.npy."""
    return (
        f"curl -s http://127.0.0.1:8000{path} -H 'content-type: application/x-npy' "
        f"-H 'accept: application/x-npy' --url-query 'request={request}' "
        "--data-binary @points.npy -o out.npy"
    )


@dataclass(frozen=True)
class Rendering:
    """The answer in another media type, drawn from the handler's payload by ``render``: sent
    when ``Accept`` prefers ``media_type`` (content negotiation, as for :class:`Binary`
    answers). ``render`` raises a 406 problem when the payload has nothing to draw."""

    media_type: str
    render: Callable[[Any], bytes]
    doc: str  #: for the operation's description


@dataclass(frozen=True)
class Serving:
    """How an operation's request is served, beyond what FastAPI's decorator says.

    ``offload`` runs the handler in the thread pool: always (True), or when ``offload(body)``
    says the parsed request asks for much work (a 100-byte request can ask for 100,000 frames).
    Bodies larger than ``ROTATION_INLINE_MAX_BYTES`` (or ``inline_max_bytes``, if lower) are
    parsed and computed there too: such work takes from ten milliseconds to seconds, and inline
    it would stall every other request on the event loop. The hop itself is cheap (~0.1 ms), but
    a 60 KB rotate took 3.3 ms offloaded against 2.1 ms inline (GIL hand-offs while the worker
    thread parses), so small requests stay inline.
    """

    offload: bool | Callable[[Any], bool] = False
    inline_max_bytes: int | None = None
    binary: Binary | None = None
    renderings: tuple[Rendering, ...] = ()


Endpoint = TypeVar("Endpoint", bound=Callable[..., Any])


def serving(**options: Any) -> Callable[[Endpoint], Endpoint]:
    """Attach :class:`Serving` options to a handler (put it below ``@router.post``)."""

    def attach(endpoint: Endpoint) -> Endpoint:
        endpoint.__serving__ = Serving(**options)  # type: ignore[attr-defined]
        return endpoint

    return attach


def _media(content_type: str) -> str:
    return content_type.split(";", 1)[0].strip().lower()


def _is_json(media: str) -> bool:
    return media == JSON_MEDIA_TYPE or (
        media.startswith("application/") and media.endswith("+json")
    )


def query_value(scope: Scope, name: str) -> str | None:
    """The last value of query parameter ``name``, as Starlette's ``query_params`` would give
    it, without building them all."""
    found = None
    if not scope["query_string"]:
        return found
    for part in scope["query_string"].decode("latin-1").split("&"):
        key, _, value = part.partition("=")
        if unquote_plus(key) == name:
            found = _unquote(value)
    return found


def _unquote(value: str) -> str:
    """``urllib.parse.unquote_plus``, with the %XX escapes decoded at C speed by the
    ``unicode_escape`` codec: the pure-Python original costs ~10 µs for a JSON ``request``
    (every brace and quote is an escape), a tenth of a small binary request. Anything unusual
    (a stray %, bytes that are not UTF-8) goes to the original, which tolerates them."""
    if "%" not in value:
        return value.replace("+", " ")
    escaped = value.replace("\\", "\\\\").replace("%", "\\x").replace("+", " ")
    try:
        raw = escaped.encode("latin-1").decode("unicode_escape").encode("latin-1")
        return raw.decode("utf-8")
    except (UnicodeDecodeError, UnicodeEncodeError):
        return unquote_plus(value)


def header(scope: Scope, name: bytes) -> str:
    """The first value of request header ``name`` (lowercase), or ""."""
    for key, value in scope["headers"]:
        if key == name:
            decoded: str = value.decode("latin-1")
            return decoded
    return ""


async def read_body(request: Request) -> bytes:
    """The whole request body (Starlette's ``Request.body`` with less bookkeeping)."""
    chunks: list[bytes] = []
    while True:
        message = await request.receive()
        if message["type"] == "http.disconnect":
            raise ClientDisconnect()
        chunks.append(message.get("body", b""))
        if not message.get("more_body", False):
            return chunks[0] if len(chunks) == 1 else b"".join(chunks)


class OperationRoute(APIRoute):
    """A FastAPI route served by :meth:`get_route_handler` (see the module doc)."""

    def __init__(self, path: str, endpoint: Callable[..., Any], **kwargs: Any) -> None:
        self.serving: Serving = getattr(endpoint, "__serving__", Serving())
        binary = self.serving.binary
        if binary is not None:
            kwargs["description"] = (kwargs.get("description") or "") + BINARY_DOC.format(
                result=binary.shape, example=binary.example, items=binary.items,
                columns=binary.columns, row=binary.row,
            )  # fmt: skip
        for rendering in self.serving.renderings:
            kwargs["description"] = (kwargs.get("description") or "") + rendering.doc
        #: media types of the answer other than JSON, which ``Accept`` may ask for
        self.answers: tuple[str, ...] = (
            *(arrays.BINARY_TYPES if binary else ()),
            *(r.media_type for r in self.serving.renderings),
        )
        super().__init__(path, endpoint, **kwargs)
        dependant = self.dependant
        if (
            len(dependant.body_params) != 1
            or dependant.query_params
            or dependant.path_params
            or dependant.header_params
            or dependant.cookie_params
            or any(d.call is not app_settings for d in dependant.dependencies)
        ):
            raise TypeError(
                f"{self.name}: an operation takes one body and, optionally, AppSettings"
            )
        self.body_param = dependant.body_params[0]
        self.settings_param = next((d.name for d in dependant.dependencies), None)
        field_info = self.body_param.field_info
        body_type: Any = field_info.annotation
        if field_info.metadata:  # e.g. the Discriminator of a union body
            body_type = Annotated[(body_type, *field_info.metadata)]
        self.adapter: TypeAdapter[Any] = TypeAdapter(body_type)
        self.fields_adapter: TypeAdapter[Any] | None = None
        if binary is not None:
            self.fields_model = self._fields_model(binary)
            self.fields_adapter = TypeAdapter(self.fields_model)

    def _fields_model(self, binary: Binary) -> type[BaseModel]:
        """The body model with the binary field optional: what the ``request`` query parameter
        holds when the binary body carries that field."""
        model = self.body_param.field_info.annotation
        if not (isinstance(model, type) and issubclass(model, BaseModel)):
            raise TypeError(f"{self.name}: a binary body needs a model body, not {model}")
        info = model.model_fields[binary.field]
        annotation = (
            Annotated[(info.annotation, *info.metadata)] if info.metadata else info.annotation
        )
        # a factory, not a default: pydantic deep-copies a default array for every request
        empty = Field(default_factory=lambda: np.empty((0, binary.columns)))
        fields: Any = {binary.field: (annotation, empty)}
        return create_model(f"{model.__name__}Fields", __base__=model, **fields)

    def matches(self, scope: Scope) -> tuple[Match, Scope]:
        # Routes are tried in order, and FastAPI's match of an included route costs ~1 µs; a
        # path without parameters that does not end in ours cannot match, whatever the prefix.
        if not self.param_convertors and not scope["path"].endswith(self.path_format):
            return Match.NONE, {}
        return super().matches(scope)

    # --- parsing --------------------------------------------------------------------------

    def parse_json(self, body: bytes, settings: Settings) -> Any:
        """Validate a JSON body; 400/422 problems located at JSON paths. A body with more
        commas, brackets and braces (or colons) than the largest valid request needs is refused
        unparsed (see ``Settings.max_json_tokens``)."""
        if not body.strip():
            msg = "the request body is empty; send a JSON object"
            raise ApiError("malformed-json", msg, [item(("body",), msg, "json_invalid")])
        # A count can only exceed its limit in a body longer than the limit, so small bodies
        # skip the scans (each pass over 64 KB costs ~40 µs).
        if len(body) > settings.max_json_tokens:
            tokens = body.count(b",") + body.count(b"[") + body.count(b"{")
            if tokens > settings.max_json_tokens:
                raise limit_exceeded(("body",), "JSON values and containers", tokens,
                                     settings.max_json_tokens)  # fmt: skip
        if len(body) > settings.max_json_members:
            members = body.count(b":")
            if members > settings.max_json_members:
                raise limit_exceeded(("body",), "JSON object members", members,
                                     settings.max_json_members)  # fmt: skip
        try:
            return self.adapter.validate_json(body, strict=True)
        except ValidationError as exc:
            raise from_validation_error(exc, self.adapter.core_schema) from None

    def parse_fields(self, request: str | None) -> Any:
        """The ``request`` query parameter: a JSON object of every field but the binary one."""
        assert self.fields_adapter is not None and self.serving.binary is not None
        name = self.serving.binary.field
        if request is None:
            msg = "with a binary body, send the other fields as a JSON object in the query "
            msg += "parameter `request`"
            raise ApiError("missing-request-fields", msg, [item(QUERY_LOC, msg, "missing")])
        try:
            fields = self.fields_adapter.validate_json(request, strict=True)
        except ValidationError as exc:
            schema = self.fields_adapter.core_schema
            raise from_validation_error(exc, schema, prefix=QUERY_LOC) from None
        if name in fields.model_fields_set:
            msg = f"`request` must not hold `{name}`: they are the binary body"
            raise ApiError("validation-error", msg, [item((*QUERY_LOC, name), msg, "extra")])
        return fields

    def parse(self, raw: bytes, media: str, query: str | None, settings: Settings) -> Any:
        binary = self.serving.binary
        if binary is not None and media in arrays.BINARY_TYPES:
            array = arrays.decode(raw, media, binary.field, binary.columns)
            fields = self.parse_fields(query)  # a fresh model of ours: set the field in place
            setattr(fields, binary.field, array)
            return fields
        body = self.parse_json(raw, settings)
        if query is not None:  # only used with binary bodies, but never wrong
            self.parse_fields(query)
        return body

    # --- answering ------------------------------------------------------------------------

    @staticmethod
    def locate(error: RotationError, body: Any) -> ApiError:
        """Place a core domain error that the handler did not place (with
        :func:`~service.api.errors.sources`): at the body field named like the core function's
        input, with the error's batch index, else at the whole body."""
        if error.field and error.field in getattr(type(body), "model_fields", {}):
            return domain_problem(error, ("body", error.field, *error.index))
        return domain_problem(error, ("body",))

    def in_query(self, error: ApiError, body: Any) -> ApiError:
        """``error``, its locations in the fields of a binary body's request moved from
        ``body.<field>`` to the query parameter they came in, ``query.request.<field>``
        (handlers and the conventions place them in the body, as for a JSON request)."""
        binary = self.serving.binary
        if binary is not None and type(body) is self.fields_model:
            error.errors = [
                {**e, "loc": [*QUERY_LOC, *loc[1:]]}
                if len(loc := e["loc"]) > 1 and loc[0] == "body" and loc[1] != binary.field
                else e
                for e in error.errors
            ]
        return error

    def respond(
        self, body: Any, answer: str | None, settings: Settings
    ) -> tuple[bytes, str, RawHeaders]:
        kwargs = {self.body_param.name: body}
        if self.settings_param:
            kwargs[self.settings_param] = settings
        binary = self.serving.binary
        endpoint = self.endpoint
        if binary is not None and binary.answer is not None and answer in arrays.BINARY_TYPES:
            endpoint = binary.answer
        try:
            # NumPy overflow is refused where results are rendered; a warning would be noise.
            with np.errstate(all="ignore"):
                payload = endpoint(**kwargs)
        except RotationError as exc:
            raise self.in_query(self.locate(exc, body), body) from None
        except ApiError as exc:
            raise self.in_query(exc, body) from None
        if answer is None:
            return orjson.dumps(payload, default=_contiguous, option=NUMPY), JSON_MEDIA_TYPE, []
        # orjson writes UTF-8, which the conventions' ASCII names are in any header encoding
        headers = [(b"x-conventions", orjson.dumps(payload.get("conventions", {})))]
        for rendering in self.serving.renderings:
            if answer == rendering.media_type:
                return rendering.render(payload), answer, headers
        assert self.serving.binary is not None
        return arrays.encode(self.serving.binary.result(payload), answer), answer, headers

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        binary = self.serving.binary
        accepted = (JSON_MEDIA_TYPE, *arrays.BINARY_TYPES) if binary else (JSON_MEDIA_TYPE,)
        offload = self.serving.offload
        answers = self.answers
        vary = [(b"vary", b"Accept")] if answers else []

        async def handle(request: Request) -> Response:
            scope = request.scope
            media = _media(header(scope, b"content-type"))
            if not (_is_json(media) or media in accepted):
                msg = f"expected Content-Type {' or '.join(accepted)}, got {media or 'none'!r}"
                raise ApiError(
                    "unsupported-media-type",
                    msg,
                    [item(("header", "content-type"), msg, "unsupported_media_type")],
                    headers={"Accept-Post": ", ".join(accepted)},
                )
            raw = await read_body(request)
            settings: Settings = request.app.state.settings
            answer = arrays.negotiate(header(scope, b"accept"), answers) if answers else None
            query = query_value(scope, "request") if binary else None
            limit = min(settings.inline_max_bytes,
                        self.serving.inline_max_bytes or settings.inline_max_bytes)  # fmt: skip
            # pictures take milliseconds to draw (bounded, but not for the event loop)
            drawn = answer is not None and answer not in arrays.BINARY_TYPES
            if offload is True or len(raw) > limit or drawn:

                def work() -> tuple[bytes, str, RawHeaders]:
                    return self.respond(self.parse(raw, media, query, settings), answer, settings)

                data, media_out, extra = await run_in_threadpool(work)
            else:
                body = self.parse(raw, media, query, settings)
                if offload and offload(body):
                    data, media_out, extra = await run_in_threadpool(
                        self.respond, body, answer, settings
                    )
                else:
                    data, media_out, extra = self.respond(body, answer, settings)
            return Answer(data, media_out, extra + vary if vary else extra)

        return handle


RawHeaders = list[tuple[bytes, bytes]]


class Answer(Response):
    """A 200 answer whose headers are given as they are sent. Starlette's ``Response`` builds
    them from a mapping, encoding and searching it (~2.5 µs of a ~100 µs request)."""

    def __init__(self, body: bytes, media_type: str, headers: RawHeaders) -> None:
        self.status_code = 200
        self.background = None
        self.body = body
        self.raw_headers = [
            (b"content-length", str(len(body)).encode()),
            (b"content-type", media_type.encode()),
            *headers,
        ]


NUMPY = orjson.OPT_SERIALIZE_NUMPY


def _contiguous(value: Any) -> Any:
    """orjson serialises C-contiguous arrays only; views (transposes, slices) are copied."""
    if isinstance(value, np.ndarray):
        return np.ascontiguousarray(value)
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


BINARY_DOC = """

**Binary arrays.** Instead of JSON, {items} may be the body as a NumPy `.npy` array
(`Content-Type: application/x-npy`, float64, shape (n, {columns})) or as raw little-endian
float64 (`application/octet-stream`, {row}), with the other fields as a JSON object in the
`request` query parameter. `Accept: application/x-npy` (or `application/octet-stream`) answers
with the result in that format ({result}), and the conventions in the `X-Conventions` header.
For example, with the array written by `numpy.save`:

    {example}
"""


def binary_openapi(operation: dict[str, Any], fields_ref: str) -> None:
    """What FastAPI cannot say about a binary operation: the binary media types of its body and
    answer, and the ``request`` query parameter (whose schema, ``fields_ref``, the caller adds
    to the components)."""
    binary_schema = {"schema": {"type": "string", "format": "binary"}}
    operation.setdefault("parameters", []).append(
        {
            "name": "request",
            "in": "query",
            "required": False,
            "description": "With a binary body (required then): the request's other fields, "
            "as a JSON object. With a JSON body it is not needed, and checked if sent.",
            "content": {JSON_MEDIA_TYPE: {"schema": {"$ref": fields_ref}}},
        }
    )
    operation["requestBody"]["content"].update(dict.fromkeys(arrays.BINARY_TYPES, binary_schema))
    operation["requestBody"]["description"] = "JSON, or the array as a binary body (see above)."
    success = operation["responses"]["200"]
    success["content"].update(copy.deepcopy(dict.fromkeys(arrays.BINARY_TYPES, binary_schema)))
    success["headers"] = {
        "X-Conventions": {
            "description": "With a binary answer: the conventions, as JSON.",
            "schema": {"type": "string"},
        }
    }
