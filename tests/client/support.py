"""Helpers of the client's tests: the JSON answer as a plain HTTP call gets it, and equality of
a client answer (with NumPy arrays) and such a JSON answer."""

from __future__ import annotations

import asyncio
from collections.abc import Callable, Coroutine
from typing import Any

import httpx
import numpy as np
from rotation_client import AsyncClient, Client


def raw(base: str, path: str, body: Any = None, **headers: str) -> Any:
    """The JSON answer of a plain httpx call: POST ``body`` as JSON, or GET without one."""
    url = f"{base}{path}"
    if body is None:
        response = httpx.get(url, headers=headers, timeout=60)
    else:
        response = httpx.post(url, json=body, headers=headers, timeout=60)
    assert response.status_code == 200, response.text
    return response.json()


def same(answer: Any, expected: Any, path: str = "") -> None:
    """Assert that a client answer equals a JSON answer exactly: the same keys, the same
    numbers, and every ``points`` and ``frames`` array a float64 ndarray."""
    if isinstance(expected, dict):
        assert isinstance(answer, dict), path
        assert list(answer) == list(expected), (path, list(answer), list(expected))
        for name in expected:
            if name in ("points", "frames") and not (
                expected[name] and isinstance(expected[name][0], dict)
            ):
                array = answer[name]
                assert isinstance(array, np.ndarray) and array.dtype == np.float64, path
                want = np.array(expected[name], dtype=np.float64)
                assert array.size == want.size == 0 or np.array_equal(array, want), path
            else:
                same(answer[name], expected[name], f"{path}.{name}")
    elif isinstance(expected, list):
        assert isinstance(answer, list) and len(answer) == len(expected), path
        for i, (a, e) in enumerate(zip(answer, expected, strict=True)):
            same(a, e, f"{path}[{i}]")
    else:
        assert answer == expected and type(answer) is type(expected), (path, answer, expected)


def both(
    base: str, call: Callable[[Any], Any], **options: Any
) -> tuple[dict[str, Any], dict[str, Any]]:
    """``call(client)`` with a sync ``Client`` and with an ``AsyncClient``: both answers."""
    with Client(base, **options) as client:
        sync = call(client)

    async def run() -> Any:
        async with AsyncClient(base, **options) as client:
            return await call(client)

    return sync, asyncio.run(run())


def run_async(make: Callable[[AsyncClient], Coroutine[Any, Any, Any]], base: str,
              **options: Any) -> Any:  # fmt: skip
    async def run() -> Any:
        async with AsyncClient(base, **options) as client:
            return await make(client)

    return asyncio.run(run())


def attempt(mode: str, call: Callable[[Any], Any], base: str, **options: Any) -> Any:
    """``call(client)`` with a ``Client`` (mode "sync") or an ``AsyncClient`` ("async")."""
    if mode == "sync":
        with Client(base, **options) as client:
            return call(client)
    return run_async(call, base, **options)
