"""Regressions for findings of an attack run that an in-process client can show: /metrics label
sets bounded whatever the method, no open redirect on a trailing slash, a CORS refusal in
problem+json, HEAD wherever GET is served, rigid-body answers for tiny inertia, no huge path
echoed, and the concurrency limit counting requests once their body has arrived. (The ones that
need a real server are in tests/test_attacks.py.)"""

from __future__ import annotations

import asyncio
import re
from collections.abc import Iterator

import httpx
import pytest
from fastapi import Request
from fastapi.testclient import TestClient

from service.config import Settings
from service.main import create_app

from ..helpers import problem

CARDAN = {"rotation": {"type": "cardan", "angles": [0, 0, 0]}, "to": ["quaternion"]}
#: methods an HTTP parser (llhttp) accepts beyond the common ones, and tokens that h11 would
WEBDAV = ["PROPFIND", "PROPPATCH", "MKCOL", "COPY", "MOVE", "LOCK", "UNLOCK", "SEARCH", "REPORT"]
ODD = [f"X-METHOD-{i}" for i in range(40)]


def test_metrics_fold_unknown_methods_into_one_label() -> None:
    with TestClient(create_app(Settings(access_log=False))) as c:
        for method in WEBDAV + ODD:
            c.request(method, "/v1/convert")
            c.request(method, "/no/such/path")
        c.post("/v1/convert", json=CARDAN)
        text = c.get("/metrics").text
    methods = set(re.findall(r'rotation_requests_total\{method="([^"]*)"', text))
    assert methods == {"POST", "other"}, methods
    assert 'rotation_requests_total{method="other",route="/v1/convert",status="405"} 49.0' in text
    assert len(text) < 20_000, len(text)  # was ~1.5 KB per new method and route


def test_a_trailing_slash_does_not_redirect_to_the_host_header() -> None:
    with TestClient(create_app(Settings(access_log=False))) as c:
        r = c.post(
            "/v1/convert/", json=CARDAN, headers={"host": "evil.example"}, follow_redirects=False
        )
    assert "evil.example" not in r.headers.get("location", "")
    body = problem(r, 404, "not-found")
    assert "/v1/convert" in body["detail"]  # says where the operation is


@pytest.fixture(scope="module")
def cors() -> Iterator[TestClient]:
    with TestClient(create_app(Settings(cors_origins=("https://app.example",)))) as c:
        yield c


def test_a_cors_refusal_is_a_problem(cors: TestClient) -> None:
    preflight = {"origin": "https://evil.example", "access-control-request-method": "POST"}
    r = cors.options("/v1/convert", headers=preflight)
    body = problem(r, 400, "cors-refused")
    assert "origin" in body["detail"].lower()
    assert "access-control-allow-origin" not in r.headers
    allowed = cors.options("/v1/convert", headers={**preflight, "origin": "https://app.example"})
    assert allowed.status_code == 200  # the allow-list still works


@pytest.mark.parametrize("path", ["/metrics", "/problems/validation-error", "/healthz"])
def test_head_is_served_wherever_get_is(client: TestClient, path: str) -> None:
    get, head = client.get(path), client.head(path)
    assert get.status_code == 200
    assert head.status_code == 200, head.text
    assert head.headers["content-type"] == get.headers["content-type"]
    assert head.content == b""


def rigid(client: TestClient, inertia: list[float], omega: list[float]) -> dict[str, object]:
    r = client.post(
        "/v1/rigid-body",
        json={"inertia": inertia, "omega": omega, "dt": 0.01, "steps": 3, "to": ["quaternion"]},
    )
    assert r.status_code == 200, r.text
    out: dict[str, object] = r.json()
    return out


def test_rigid_body_reports_a_tiny_omega_that_i_omega_underflows(client: TestClient) -> None:
    # I ω = 1e-600 underflows float64; ω itself is representable and must come back
    out = rigid(client, [1e-300, 1e-300, 1e-300], [1e-300, 0, 0])
    frames = out["frames"]
    assert isinstance(frames, list)
    for frame in frames:  # a symmetric body spins steadily about its axis
        assert frame["omega_body"] == pytest.approx([1e-300, 0, 0], rel=1e-12, abs=0)
        assert frame["omega_world"] == pytest.approx([1e-300, 0, 0], rel=1e-12, abs=0)
    assert frames[0]["omega_body"] == [1e-300, 0.0, 0.0]  # frame 0 is the input


def test_rigid_body_motion_does_not_depend_on_the_unit_of_inertia(client: TestClient) -> None:
    # Euler's equations are homogeneous in I: scaling it changes L and E, never ω or q
    reference = rigid(client, [1, 2, 3], [1, 2, 3])
    for scale in (1e-300, 1e-310, 1e300):
        scaled = rigid(client, [scale, 2 * scale, 3 * scale], [1, 2, 3])
        for got, want in zip(scaled["frames"], reference["frames"], strict=True):  # type: ignore[call-overload]
            assert got["omega_body"] == pytest.approx(want["omega_body"], rel=1e-9)
            q, p = got["rotation"]["quaternion"], want["rotation"]["quaternion"]
            assert q == pytest.approx(p, rel=1e-9, abs=1e-12)


def test_rigid_body_blames_the_inertia_for_moments_too_far_apart(client: TestClient) -> None:
    r = client.post(
        "/v1/rigid-body",
        json={"inertia": [1e-310, 1, 1], "omega": [1, 1, 1], "dt": 0.01, "steps": 3},
    )
    body = problem(r, 422, "invalid-inertia")
    assert body["errors"][0]["loc"] == ["body", "inertia"]
    assert "dt" not in body["detail"]


def test_a_huge_url_is_not_echoed_whole(client: TestClient) -> None:
    r = client.get("/v1/" + "a" * 60_000 + "/")  # as long as the client library allows
    body = problem(r, 404, "not-found")
    assert len(r.content) < 2_000, len(r.content)
    assert body["instance"].endswith("(60005 characters)")


def test_a_request_counts_against_the_limit_once_its_body_has_arrived() -> None:
    """The refusal still comes, as a 503 problem, when the body of a request over the limit has
    arrived (slow bodies themselves: tests/test_attacks.py)."""
    app = create_app(Settings(max_in_flight=1, access_log=False))
    release = asyncio.Event()

    @app.post("/v1/slow")
    async def slow(request: Request) -> dict[str, int]:
        await request.body()
        await release.wait()
        return {"ok": 1}

    async def scenario() -> tuple[int, httpx.Response]:
        transport = httpx.ASGITransport(app=app)
        async with httpx.AsyncClient(transport=transport, base_url="http://t") as c:
            busy = asyncio.create_task(c.post("/v1/slow", content=b"x"))
            await asyncio.sleep(0.05)
            refused = await c.post("/v1/convert", json=CARDAN)
            release.set()
            return (await busy).status_code, refused

    served, refused = asyncio.run(scenario())
    assert served == 200
    problem(refused, 503, "overloaded")
    assert refused.headers["retry-after"] == "1"
