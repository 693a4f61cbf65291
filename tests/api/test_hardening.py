"""Body limits, concurrency limit, API keys, CORS, request ids, access logs and metrics."""

from __future__ import annotations

import asyncio
import json
import logging
from collections.abc import Iterator

import httpx
import pytest
from fastapi.testclient import TestClient
from starlette.types import Receive, Scope, Send

from service.api.middleware import ConcurrencyLimit
from service.config import Settings
from service.main import create_app

from ..helpers import problem

KEY_A, KEY_B = "a" * 20, "b" * 24
CARDAN = {"rotation": {"type": "cardan", "angles": [0, 0, 0]}, "to": ["quaternion"]}


@pytest.fixture(scope="module")
def limited() -> Iterator[TestClient]:
    with TestClient(create_app(Settings(max_body_bytes=4096))) as c:
        yield c


@pytest.fixture(scope="module")
def keyed() -> Iterator[TestClient]:
    settings = Settings(api_keys=(KEY_A, KEY_B), cors_origins=("https://app.example",))
    with TestClient(create_app(settings)) as c:
        yield c


def test_body_over_the_limit_is_refused_before_parsing(limited: TestClient) -> None:
    junk = b"{" * 5000  # not even JSON: the size is checked first
    r = limited.post("/v1/convert", content=junk, headers={"content-type": "application/json"})
    body = problem(r, 413, "body-too-large")
    assert "4096" in body["detail"]


def test_chunked_body_over_the_limit_is_refused(limited: TestClient) -> None:
    def chunks() -> Iterator[bytes]:
        yield b'{"rotation": {"type": "cardan", "angles": [0, 0, 0]}, "points": ['
        for _ in range(1000):
            yield b"[1, 2, 3],"

    r = limited.post("/v1/rotate", content=chunks(), headers={"content-type": "application/json"})
    problem(r, 413, "body-too-large")
    assert limited.post("/v1/convert", json=CARDAN).status_code == 200  # still serving


def test_concurrency_limit_answers_503_with_retry_after() -> None:
    release = asyncio.Event()

    async def slow_app(scope: Scope, receive: Receive, send: Send) -> None:
        await release.wait()
        await send({"type": "http.response.start", "status": 200, "headers": []})
        await send({"type": "http.response.body", "body": b"ok"})

    async def scenario() -> tuple[int, httpx.Response]:
        app = ConcurrencyLimit(slow_app, limit=2)
        transport = httpx.ASGITransport(app=app)
        async with httpx.AsyncClient(transport=transport, base_url="http://t") as c:
            busy = [asyncio.create_task(c.get("/v1/x")) for _ in range(2)]
            await asyncio.sleep(0.05)
            refused = await c.get("/v1/x")
            health = asyncio.create_task(c.get("/healthz"))  # exempt: waits, not refused
            await asyncio.sleep(0.05)
            release.set()
            done = await asyncio.gather(*busy, health)
            return sum(r.status_code == 200 for r in done), refused

    served, refused = asyncio.run(scenario())
    assert served == 3
    problem(refused, 503, "overloaded")
    assert refused.headers["retry-after"] == "1"


def test_api_key_required_when_configured(keyed: TestClient) -> None:
    r = keyed.post("/v1/convert", json=CARDAN)
    body = problem(r, 401, "unauthorized")
    assert body["errors"][0]["loc"] == ["header", "x-api-key"]
    assert r.headers["www-authenticate"].startswith("ApiKey")
    problem(keyed.post("/v1/convert", json=CARDAN, headers={"x-api-key": KEY_A + "x"}), 401,
            "unauthorized")  # fmt: skip
    assert keyed.post("/v1/convert", json=CARDAN, headers={"x-api-key": KEY_A}).status_code == 200
    assert keyed.post("/v1/convert", json=CARDAN, headers={"x-api-key": KEY_B}).status_code == 200
    bearer = {"authorization": f"Bearer {KEY_B}"}
    assert keyed.post("/v1/convert", json=CARDAN, headers=bearer).status_code == 200
    assert keyed.get("/healthz").status_code == 200  # probes need no key
    problem(keyed.get("/metrics"), 401, "unauthorized")


def test_api_keys_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROTATION_API_KEYS", f"{KEY_A}, {KEY_B}")
    monkeypatch.setenv("ROTATION_CORS_ORIGINS", "https://a.example,https://b.example")
    settings = Settings()
    assert settings.api_keys == (KEY_A, KEY_B)
    assert settings.cors_origins == ("https://a.example", "https://b.example")
    monkeypatch.setenv("ROTATION_API_KEYS", "short")
    with pytest.raises(ValueError, match="16 characters"):
        Settings()


def test_openapi_documents_the_key_when_configured(keyed: TestClient) -> None:
    spec = keyed.get("/openapi.json", headers={"x-api-key": KEY_A}).json()
    assert spec["components"]["securitySchemes"]["ApiKey"]["name"] == "X-API-Key"
    op = spec["paths"]["/v1/convert"]["post"]
    assert op["security"] == [{"ApiKey": []}]
    assert "401" in op["responses"]
    assert "401" not in spec["paths"]["/healthz"]["get"]["responses"]


def test_cors_is_off_by_default_and_follows_the_allow_list(
    client: TestClient, keyed: TestClient
) -> None:
    preflight = {"origin": "https://app.example", "access-control-request-method": "POST"}
    r = client.options("/v1/convert", headers=preflight)
    assert "access-control-allow-origin" not in r.headers
    r = keyed.options("/v1/convert", headers=preflight)
    assert r.status_code == 200
    assert r.headers["access-control-allow-origin"] == "https://app.example"
    r = keyed.options("/v1/convert", headers={**preflight, "origin": "https://evil.example"})
    assert "access-control-allow-origin" not in r.headers


def test_request_id_is_echoed_or_made(client: TestClient) -> None:
    r = client.post("/v1/convert", json=CARDAN, headers={"x-request-id": "trace-42.a:b_c"})
    assert r.headers["x-request-id"] == "trace-42.a:b_c"
    made = client.post("/v1/convert", json=CARDAN).headers["x-request-id"]
    assert len(made) == 32
    bad = client.post("/v1/convert", json=CARDAN, headers={"x-request-id": "<script>"})
    assert bad.headers["x-request-id"] != "<script>"
    assert client.post("/v1/convert", content=b"{").headers["x-request-id"]  # errors too


def test_access_log_is_one_json_line_per_request(client: TestClient) -> None:
    lines: list[str] = []

    class Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            lines.append(self.format(record))

    handler = Collect()
    handler.setFormatter(logging.getLogger("service").handlers[0].formatter)
    logger = logging.getLogger("service.access")
    logger.addHandler(handler)
    try:
        client.post("/v1/convert", json=CARDAN, headers={"x-request-id": "log-me"})
    finally:
        logger.removeHandler(handler)
    entry = json.loads(lines[-1])
    assert entry["request_id"] == "log-me"
    assert entry["route"] == "/v1/convert"
    assert entry["status"] == 200
    assert entry["method"] == "POST"
    assert entry["duration_ms"] >= 0


def test_access_log_setting_is_the_apps_own() -> None:
    """Two apps in one process (tests, the benchmarks): the one made with access_log=False
    does not switch off the other's log (it toggled the shared logger, so whichever app was
    made last decided for both)."""
    records: list[logging.LogRecord] = []

    class Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            records.append(record)

    logged, quiet = create_app(Settings()), create_app(Settings(access_log=False))
    handler, logger = Collect(), logging.getLogger("service.access")
    logger.addHandler(handler)
    try:
        with TestClient(logged) as a, TestClient(quiet) as b:
            a.post("/v1/convert", json=CARDAN, headers={"x-request-id": "logged"})
            b.post("/v1/convert", json=CARDAN, headers={"x-request-id": "quiet"})
    finally:
        logger.removeHandler(handler)
    assert [r.fields["request_id"] for r in records] == ["logged"]  # type: ignore[attr-defined]


def test_metrics_count_requests_per_route_and_status() -> None:
    with TestClient(create_app(Settings())) as c:
        for _ in range(3):
            c.post("/v1/convert", json=CARDAN)
        c.post("/v1/convert", content=b"{", headers={"content-type": "application/json"})
        c.get("/no/such/path")
        text = c.get("/metrics").text
    assert 'rotation_requests_total{method="POST",route="/v1/convert",status="200"} 3.0' in text
    assert 'rotation_requests_total{method="POST",route="/v1/convert",status="400"} 1.0' in text
    assert 'route="unmatched",status="404"' in text
    assert "rotation_request_duration_seconds_bucket" in text
    assert "rotation_requests_in_flight" in text


def test_metrics_can_be_switched_off() -> None:
    with TestClient(create_app(Settings(metrics_enabled=False))) as c:
        assert c.get("/metrics").status_code == 404


def test_an_unexpected_error_is_a_bare_500_problem_with_its_request_id() -> None:
    app = create_app(Settings(access_log=False))

    @app.get("/boom")
    async def boom() -> None:
        raise RuntimeError("/secret/path/in/a/traceback")

    with TestClient(app, raise_server_exceptions=False) as c:
        r = c.get("/boom", headers={"x-request-id": "trace-500"})
        text = c.get("/metrics").text
    body = problem(r, 500, "internal-error")
    assert r.headers["x-request-id"] == "trace-500"
    assert "secret" not in r.text and "Traceback" not in r.text
    assert body["detail"] == "The server failed to answer this request."
    assert 'route="/boom",status="500"' in text


def test_docs_need_no_key(keyed: TestClient) -> None:
    assert keyed.get("/openapi.json").status_code == 200
    assert keyed.get("/docs").status_code == 200
