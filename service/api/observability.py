"""Request ids, structured access logs and Prometheus metrics.

Every response carries ``X-Request-ID``: the client's own if it sent a reasonable one (up to 128
characters of ``A-Z a-z 0-9 . _ : -``), otherwise a fresh UUID. Every request is logged as one
JSON line on the ``service.access`` logger, and counted in ``/metrics``:

- ``rotation_requests_total{route, method, status}``
- ``rotation_request_duration_seconds{route, method, status}`` (histogram)
- ``rotation_requests_in_flight`` (per worker; summed over live workers)

``route`` is the route template (``/v1/convert``), or ``unmatched`` for unknown paths, and
``method`` one of the standard methods or ``other``, so clients cannot create unbounded label sets
(the HTTP parser accepts some 30 methods, PROPFIND and the like: each was a new series per route
and status, and large expositions cost the event loop 0.1-0.2 s per scrape).

With several worker processes the metrics are shared through prometheus-client's multiprocess
mode: when ``PROMETHEUS_MULTIPROC_DIR`` is set (the console script sets it for more than one
worker), every worker writes there and ``/metrics`` on any worker reports the sum.
"""

from __future__ import annotations

import json
import logging
import os
import re
import sys
import time
import uuid
from typing import Any

from fastapi import APIRouter, Request, Response
from prometheus_client import (
    CONTENT_TYPE_LATEST,
    CollectorRegistry,
    Counter,
    Gauge,
    Histogram,
    disable_created_metrics,
    generate_latest,
    multiprocess,
)
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from .errors import ApiError, problem_response
from .errors import logger as errors_log

access_log = logging.getLogger("service.access")

_REQUEST_ID = re.compile(r"[A-Za-z0-9._:-]{1,128}")
#: Methods counted under their own name (RFC 9110 and PATCH); the rest are "other".
METHODS = frozenset(
    {"GET", "HEAD", "POST", "PUT", "DELETE", "CONNECT", "OPTIONS", "TRACE", "PATCH"}
)
_BUCKETS = (0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0)


class Metrics:
    """The service's metrics, in a registry of their own (one per app)."""

    def __init__(self) -> None:
        disable_created_metrics()  # type: ignore[no-untyped-call]  # *_created: noise
        self.registry = CollectorRegistry(auto_describe=True)
        labels = ("route", "method", "status")
        self.requests = Counter(
            "rotation_requests", "Requests answered.", labels, registry=self.registry
        )
        self.latency = Histogram(
            "rotation_request_duration_seconds",
            "Time from the start of the request to the end of the response.",
            labels,
            buckets=_BUCKETS,
            registry=self.registry,
        )
        self.in_flight = Gauge(
            "rotation_requests_in_flight",
            "Requests being served.",
            registry=self.registry,
            multiprocess_mode="livesum",
        )

    def exposition(self) -> bytes:
        if "PROMETHEUS_MULTIPROC_DIR" in os.environ:
            registry = CollectorRegistry()
            multiprocess.MultiProcessCollector(registry)  # type: ignore[no-untyped-call]
            return generate_latest(registry)
        return generate_latest(self.registry)


class JsonFormatter(logging.Formatter):
    """One JSON object per line: time, level, logger, message and the record's extra fields."""

    def format(self, record: logging.LogRecord) -> str:
        entry: dict[str, Any] = {
            "time": self.formatTime(record, "%Y-%m-%dT%H:%M:%S") + f".{int(record.msecs):03d}Z",
            "level": record.levelname.lower(),
            "logger": record.name,
            "message": record.getMessage(),
        }
        entry.update(getattr(record, "fields", {}))
        if record.exc_info:
            entry["exception"] = self.formatException(record.exc_info)
        return json.dumps(entry, separators=(",", ":"))


def configure_logging() -> None:
    """JSON lines on stdout for the service's loggers (uvicorn keeps its own)."""
    root = logging.getLogger("service")
    if not any(getattr(h, "_service_json", False) for h in root.handlers):
        handler = logging.StreamHandler(sys.stdout)
        handler.setFormatter(JsonFormatter())
        handler._service_json = True  # type: ignore[attr-defined]
        root.addHandler(handler)
        root.propagate = False
    root.setLevel(logging.INFO)


def _route_template(scope: Scope) -> str:
    path = getattr(scope.get("route"), "path_format", None)
    return path if isinstance(path, str) else "unmatched"


class RequestContext:
    """Outermost middleware: request id, one access-log line and metrics per request."""

    def __init__(self, app: ASGIApp, metrics: Metrics, access_log: bool = True) -> None:
        self.app = app
        self.metrics = metrics
        self.access_log = access_log  # per app: ROTATION_ACCESS_LOG

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        given = dict(scope["headers"]).get(b"x-request-id", b"").decode("latin-1")
        request_id = given if _REQUEST_ID.fullmatch(given) else uuid.uuid4().hex
        scope.setdefault("state", {})["request_id"] = request_id
        status = 500
        started = False
        start = time.perf_counter()

        async def send_with_id(message: Message) -> None:
            nonlocal status, started
            if message["type"] == "http.response.start":
                status, started = message["status"], True
                headers = list(message.get("headers", []))
                headers.append((b"x-request-id", request_id.encode()))
                message = {**message, "headers": headers}
            await send(message)

        self.metrics.in_flight.inc()
        try:
            await self.app(scope, receive, send_with_id)
        except Exception:
            # Answered here rather than by Starlette's outer error middleware, so that even a
            # 500 carries its X-Request-ID and is counted and logged under its route.
            if started:
                raise
            errors_log.exception(
                "unhandled error on %s %s [%s]", scope["method"], scope["path"], request_id
            )
            problem = ApiError("internal-error", "The server failed to answer this request.")
            await problem_response(problem, scope["path"])(scope, receive, send_with_id)
        finally:
            self.metrics.in_flight.dec()
            elapsed = time.perf_counter() - start
            route = _route_template(scope)
            method = scope["method"] if scope["method"] in METHODS else "other"
            labels = (route, method, str(status))
            self.metrics.requests.labels(*labels).inc()
            self.metrics.latency.labels(*labels).observe(elapsed)
            # probes every few seconds would drown the log; they are still counted above
            if self.access_log and (scope["path"] != "/healthz" or status != 200):
                self._log(scope, request_id, route, status, elapsed)

    @staticmethod
    def _log(scope: Scope, request_id: str, route: str, status: int, elapsed: float) -> None:
        client = scope.get("client")
        access_log.info(
            "request",
            extra={
                "fields": {
                    "request_id": request_id,
                    "method": scope["method"],
                    "path": scope["path"],
                    "route": route,
                    "status": status,
                    "duration_ms": round(elapsed * 1e3, 3),
                    "client": f"{client[0]}:{client[1]}" if client else None,
                }
            },
        )


router = APIRouter(tags=["service"])


@router.get(
    "/metrics",
    summary="Prometheus metrics",
    description="Request counts and latency histograms per route, method and status, and the "
    "requests in flight, in the Prometheus text format. Summed over worker processes.",
    response_class=Response,
    responses={
        200: {
            "content": {CONTENT_TYPE_LATEST: {"schema": {"type": "string"}}},
            "description": "Prometheus text exposition.",
        }
    },
)
async def metrics(request: Request) -> Response:
    data: bytes = request.app.state.metrics.exposition()
    return Response(data, media_type=CONTENT_TYPE_LATEST)


router.add_api_route("/metrics", metrics, methods=["HEAD"], include_in_schema=False)
