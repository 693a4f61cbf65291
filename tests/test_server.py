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


def test_metrics_are_summed_over_workers() -> None:
    body = {"rotation": {"type": "cardan", "angles": [0, 0, 0]}, "to": ["quaternion"]}
    with serve(workers="2") as server:
        for _ in range(20):  # a new connection each time: the kernel spreads them over workers
            assert httpx.post(f"{server.base}/v1/convert", json=body).status_code == 200
        texts = [httpx.get(f"{server.base}/metrics").text for _ in range(6)]
        assert server.stop() == 0
    line = 'rotation_requests_total{method="POST",route="/v1/convert",status="200"} 20.0'
    assert all(line in text for text in texts), texts[0][:2000]
