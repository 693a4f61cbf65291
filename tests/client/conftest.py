"""Live servers for the client's tests (the real console script on free loopback ports, one
worker each), and what their OpenAPI documents offer: tests of operations that other branches
add (API v1 part 2) skip, saying so, on a server without them."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import httpx
import pytest

from ..servers import Server, serve

API_KEY = "client-test-key-0123456789"


@pytest.fixture(scope="session")
def server() -> Iterator[Server]:
    with serve(workers="1") as s:
        yield s


@pytest.fixture(scope="session")
def strict_server() -> Iterator[Server]:
    """An API key, small limits and one request in flight at a time."""
    with serve(workers="1", api_keys=API_KEY, max_points="50", max_body_bytes="8192",
               max_in_flight="1") as s:  # fmt: skip
        yield s


@pytest.fixture(scope="session")
def openapi(server: Server) -> dict[str, Any]:
    document: dict[str, Any] = httpx.get(f"{server.base}/openapi.json", timeout=10).json()
    return document


def require(openapi: dict[str, Any], path: str, media: str | None = None) -> None:
    """Skip unless the server has ``path`` (taking request bodies of ``media``, if given)."""
    operation = openapi["paths"].get(path)
    if operation is None:
        pytest.skip(f"the server has no {path} (API v1 part 2; comes with another branch)")
    if media is not None:
        content = operation["post"]["requestBody"]["content"]
        if media not in content:
            pytest.skip(f"the server's {path} takes no {media} body (API v1 part 2)")
