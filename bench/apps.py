"""App factories for the HTTP benchmarks: the real app plus a bare hello-world route."""

from __future__ import annotations

from fastapi import FastAPI
from fastapi.responses import Response

from service.main import create_app


def with_hello() -> FastAPI:
    """The service with ``GET /bench/hello``: the cheapest route through the same stack."""
    app = create_app()

    @app.get("/bench/hello", include_in_schema=False)
    async def hello() -> Response:
        return Response(b'{"hello":"world"}', media_type="application/json")

    return app
