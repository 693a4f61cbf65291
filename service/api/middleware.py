"""ASGI middleware that protects the service before a handler runs.

From the outside in (see :func:`install`): the request context (request id, access log,
metrics; :mod:`service.api.observability`), CORS (only with an allow-list), the concurrency limit,
the API key check, and the request body limits. Each refusal is a problem+json answer from
:mod:`service.api.errors`, so clients see one error format whatever stopped their request.
"""

from __future__ import annotations

import asyncio
import hmac
import time
from collections.abc import Awaitable, Callable
from typing import Any

from fastapi import FastAPI
from starlette.datastructures import Headers
from starlette.middleware.cors import CORSMiddleware
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from ..config import Settings
from . import pages
from .errors import ApiError, item, logger, problem_response
from .observability import RequestContext

#: Paths served without an API key: the probe, and the documentation and the playground with
#: exactly the files they load (a browser cannot send a header to load a page; they reveal no
#: data, the playground's API calls still need a key, and ROTATION_DOCS_ENABLED=false and
#: ROTATION_PLAYGROUND_ENABLED=false remove them).
OPEN_PATHS = (
    frozenset({"/healthz", "/docs", "/docs/oauth2-redirect", "/openapi.json"}) | pages.OPEN_PATHS
)
#: Paths outside the concurrency limit (monitoring must keep working under overload).
UNLIMITED_PATHS = frozenset({"/healthz", "/metrics"})


async def _refuse(scope: Scope, receive: Receive, send: Send, problem: ApiError) -> None:
    await problem_response(problem, scope.get("path", ""))(scope, receive, send)


class ConcurrencyLimit:
    """Answer 503 with Retry-After instead of queueing when too many requests are in flight.

    The count is per worker process: each worker serves one event loop, and queueing behind a
    busy loop only adds latency. A load balancer retries 503s on another replica.

    A request with a body counts from the moment its body has arrived, not while it is still
    being sent: 256 clients that sent headers and one byte each took every slot, and every other
    request got 503 until the body timeout ended them. Bodies still arriving are bounded by
    ROTATION_BODY_TIMEOUT and ROTATION_MAX_BODY_BYTES instead (and, behind the proxy, by its
    body timeout and buffering). A request without a body counts from the start.
    """

    def __init__(self, app: ASGIApp, limit: int, retry_after: int = 1) -> None:
        self.app = app
        self.limit = limit
        self.retry_after = retry_after
        self.in_flight = 0

    def _overloaded(self) -> ApiError:
        msg = f"the server is at its limit of {self.limit} concurrent requests; retry shortly"
        return ApiError("overloaded", msg, headers={"Retry-After": str(self.retry_after)})

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["path"] in UNLIMITED_PATHS:
            await self.app(scope, receive, send)
            return
        counted = False
        if not _has_body(scope):
            if self.in_flight >= self.limit:
                await _refuse(scope, receive, send, self._overloaded())
                return
            self.in_flight += 1
            counted = True

        async def counting_receive() -> Message:
            nonlocal counted
            message = await receive()
            if not counted and message["type"] == "http.request" and not message.get("more_body"):
                if self.in_flight >= self.limit:
                    raise self._overloaded()
                self.in_flight += 1
                counted = True
            return message

        try:
            await self.app(scope, receive if counted else counting_receive, send)
        finally:
            if counted:
                self.in_flight -= 1


def _has_body(scope: Scope) -> bool:
    for name, value in scope["headers"]:
        if name == b"content-length":
            return bool(value != b"0")
        if name == b"transfer-encoding":
            return True
    return False


class ApiKeyAuth:
    """Require one of the configured API keys in the ``X-API-Key`` header (or as
    ``Authorization: Bearer <key>``), except on :data:`OPEN_PATHS`.

    Every configured key is compared with :func:`hmac.compare_digest`, all of them every time,
    so the answer time does not reveal how much of a key matched or which key it was close to.
    """

    def __init__(self, app: ASGIApp, keys: list[str]) -> None:
        self.app = app
        self.keys = [k.encode() for k in keys]

    def _authorised(self, headers: Headers) -> bool:
        given = headers.get("x-api-key")
        if given is None:
            scheme, _, token = headers.get("authorization", "").partition(" ")
            given = token.strip() if scheme.lower() == "bearer" else ""
        candidate = given.encode()
        matched = False
        for key in self.keys:
            matched |= hmac.compare_digest(candidate, key)
        return matched

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if (
            scope["type"] != "http"
            or scope["path"] in OPEN_PATHS
            or scope["method"] == "OPTIONS"  # CORS preflights carry no credentials
            or self._authorised(Headers(scope=scope))
        ):
            await self.app(scope, receive, send)
            return
        msg = "a valid API key is required in the X-API-Key header"
        problem = ApiError(
            "unauthorized",
            msg,
            [item(("header", "x-api-key"), msg, "unauthorized")],
            headers={"WWW-Authenticate": 'ApiKey header="X-API-Key"'},
        )
        await _refuse(scope, receive, send, problem)


#: Answers larger than this are sent in pieces of this size, each within the send timeout.
SEND_CHUNK = 256 * 1024


class _CutOffError(Exception):
    """The client did not accept a piece of the answer within the send timeout."""


class BodyLimits:
    """Bound the request body in size and in time, before anything parses it, and the time a
    client may take to accept the answer.

    A declared Content-Length over the limit is refused at once, without reading; a chunked (or
    lying) body is counted as it arrives and refused as soon as it passes the limit. A client
    that takes longer than ``timeout`` seconds to send its whole body gets 408, so a slow sender
    cannot hold a request slot forever.

    An answer larger than :data:`SEND_CHUNK` is handed to the server in pieces of that size,
    each of which the client must accept within ``send_timeout`` seconds. Handed over whole, a
    67 MB answer went into the transport's buffer at once, and a client that never read it held
    it (65-78 MB) for as long as it kept the connection open. Past the timeout the rest of the
    answer is dropped and the connection closed (uvicorn logs "ASGI callable returned without
    completing response"); at most one piece stays buffered until the client goes.

    The time limit is kept by one watchdog per worker rather than a timer per read: a body that
    has already arrived (the common case) then costs a dictionary entry, not the ~4 µs of an
    ``asyncio.timeout`` (a twentieth of a small request). The watchdog runs only while some
    request is reading, every ``timeout / 10`` seconds (at most 1 s), and cancels the reads that
    are past their deadline; those become 408 problems.
    """

    def __init__(
        self, app: ASGIApp, max_bytes: int, timeout: float, send_timeout: float = 20.0
    ) -> None:
        self.app = app
        self.max_bytes = max_bytes
        self.timeout = timeout
        self.send_timeout = send_timeout
        self.period = min(timeout / 10, 1.0)
        self.reading: dict[asyncio.Task[Any], float] = {}  # task -> deadline
        self.expired: set[asyncio.Task[Any]] = set()
        self.watchdog: asyncio.TimerHandle | None = None

    def _too_large(self, size: str) -> ApiError:
        msg = f"the request body ({size}) exceeds the limit of {self.max_bytes} bytes"
        return ApiError("body-too-large", msg, [item(("body",), msg, "body_too_large")])

    def _watch(self) -> None:
        now = time.monotonic()
        for task, deadline in list(self.reading.items()):
            if now >= deadline:
                del self.reading[task]
                self.expired.add(task)
                task.cancel()
        self.watchdog = None
        if self.reading:
            self.watchdog = asyncio.get_running_loop().call_later(self.period, self._watch)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        declared = Headers(scope=scope).get("content-length")
        if declared is not None and declared.isdigit() and int(declared) > self.max_bytes:
            await _refuse(scope, receive, send, self._too_large(f"{declared} bytes"))
            return
        try:
            await self.app(scope, self._limited(receive), self._paced(send))
        except _CutOffError:
            msg = "cut off %s %s: the client accepted no data for %g s"
            logger.warning(msg, scope["method"], scope["path"], self.send_timeout)

    def _paced(self, send: Send) -> Send:
        async def paced_send(message: Message) -> None:
            body = message.get("body", b"")
            if message["type"] != "http.response.body" or len(body) <= SEND_CHUNK:
                await send(message)
                return
            more = message.get("more_body", False)
            for start in range(0, len(body), SEND_CHUNK):
                # copies: a memoryview kept in the transport's buffer would pin the whole answer
                piece = bytes(body[start : start + SEND_CHUNK])
                last = start + SEND_CHUNK >= len(body)
                try:
                    async with asyncio.timeout(self.send_timeout):
                        await send({"type": "http.response.body", "body": piece,
                                    "more_body": more or not last})  # fmt: skip
                except TimeoutError:
                    raise _CutOffError() from None

        return paced_send

    def _limited(self, receive: Receive) -> Callable[[], Awaitable[Message]]:
        received = 0
        deadline: float | None = None

        async def limited_receive() -> Message:
            nonlocal received, deadline
            if deadline is None:
                deadline = time.monotonic() + self.timeout
            task = asyncio.current_task()
            assert task is not None
            self.reading[task] = deadline
            if self.watchdog is None:
                self.watchdog = asyncio.get_running_loop().call_later(self.period, self._watch)
            try:
                message = await receive()
            except asyncio.CancelledError:
                if task not in self.expired:
                    raise
                self.expired.discard(task)
                task.uncancel()
                msg = f"the request body was not received within {self.timeout:g} s"
                raise ApiError(
                    "request-timeout", msg, [item(("body",), msg, "request_timeout")]
                ) from None
            finally:
                self.reading.pop(task, None)
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_bytes:
                    raise self._too_large(f"more than {self.max_bytes} bytes")
            return message

        return limited_receive


class Cors(CORSMiddleware):
    """Starlette's CORS middleware, with its refusal of a preflight answered as problem+json
    (Starlette's own is text/plain)."""

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http" and scope["method"] == "OPTIONS":
            headers = Headers(scope=scope)
            if "origin" in headers and "access-control-request-method" in headers:
                response = self.preflight_response(request_headers=headers)
                if response.status_code >= 400:
                    kept = {k: v for k, v in response.headers.items()
                            if k == "vary" or k.startswith("access-control-")}  # fmt: skip
                    detail = bytes(response.body).decode()  # "Disallowed CORS origin, method"
                    problem = ApiError("cors-refused", detail, status=response.status_code,
                                       headers=kept)  # fmt: skip
                    response = problem_response(problem, scope["path"])
                await response(scope, receive, send)
                return
        await super().__call__(scope, receive, send)


def install(app: FastAPI, settings: Settings) -> None:
    """Add the middleware stack; the last one added runs first."""
    app.add_middleware(
        BodyLimits,
        max_bytes=settings.max_body_bytes,
        timeout=settings.body_timeout,
        send_timeout=settings.send_timeout,
    )
    if settings.api_keys:
        app.add_middleware(ApiKeyAuth, keys=list(settings.api_keys))
    app.add_middleware(ConcurrencyLimit, limit=settings.max_in_flight)
    if settings.cors_origins:
        app.add_middleware(
            Cors,
            allow_origins=list(settings.cors_origins),
            allow_methods=["GET", "POST"],
            allow_headers=["Content-Type", "X-API-Key", "Authorization", "X-Request-ID"],
            expose_headers=["X-Request-ID", "Retry-After", "X-Conventions"],
            max_age=600,
        )
    app.add_middleware(RequestContext, metrics=app.state.metrics, access_log=settings.access_log)
