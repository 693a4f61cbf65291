"""The console script really serves: uvicorn on a loopback port, settings from the environment."""

from __future__ import annotations

import httpx
import pytest

from .servers import serve


@pytest.mark.parametrize("workers", ["1", "2"])
def test_console_script_serves_and_stops_on_sigterm(workers: str) -> None:
    with serve(workers=workers) as server:
        r = httpx.post(f"{server.base}/v1/convert",
                       json={"rotation": {"type": "cardan", "angles": [0, 0, 0]},
                             "to": ["quaternion"]})  # fmt: skip
        assert r.status_code == 200
        assert r.json()["rotation"]["quaternion"] == {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}
        r = httpx.post(f"{server.base}/v1/convert", content=b"{",
                       headers={"content-type": "application/json"})  # fmt: skip
        assert r.status_code == 400
        assert r.headers["content-type"] == "application/problem+json"
        assert server.stop() == 0
