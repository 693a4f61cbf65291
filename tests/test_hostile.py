"""Hostile input against a real server: every request gets a 4xx problem+json within a second,
and the server keeps serving. (Schema-driven fuzzing is in tests/fuzz.)"""

from __future__ import annotations

import json
import socket
import time
from collections.abc import Iterator

import httpx
import pytest

from .servers import Server, serve

JSON = "application/json"
Q = '{"rotation": {"type": "quaternion", "w": %s, "x": 0, "y": 0, "z": 0}}'
M = '{"rotation": {"type": "matrix", "matrix": %s}}'
CARDAN = '{"rotation": {"type": "cardan", "angles": [0, 0, 0]}, %s}'
ROT = {"type": "cardan", "angles": [0, 0, 0]}

# (name, path, body, content type, status, problem type)
CASES: list[tuple[str, str, bytes, str | None, int, str]] = [
    ("nan-token", "/v1/convert", (Q % "NaN").encode(), JSON, 422, "validation-error"),
    ("infinity-token", "/v1/convert", (Q % "Infinity").encode(), JSON, 422, "validation-error"),
    ("minus-infinity", "/v1/convert", (Q % "-Infinity").encode(), JSON, 422, "validation-error"),
    ("1e400", "/v1/convert", (Q % "1e400").encode(), JSON, 422, "validation-error"),
    ("400-digit-integer", "/v1/convert", (Q % ("9" * 400)).encode(), JSON, 422,
     "validation-error"),
    ("4000-digit-integer", "/v1/convert", (Q % ("9" * 4000)).encode(), JSON, 422,
     "validation-error"),
    ("boolean-number", "/v1/convert", (Q % "true").encode(), JSON, 422, "validation-error"),
    ("string-number", "/v1/convert", (Q % '"1"').encode(), JSON, 422, "validation-error"),
    ("deeply-nested-arrays", "/v1/convert", b"[" * 100_000 + b"]" * 100_000, JSON, 400,
     "malformed-json"),
    ("deeply-nested-objects", "/v1/convert", b'{"a":' * 50_000 + b"1" + b"}" * 50_000, JSON,
     400, "malformed-json"),
    ("truncated-json", "/v1/convert", (Q % "1")[:-7].encode(), JSON, 400, "malformed-json"),
    ("garbage-bytes", "/v1/convert", bytes(range(256)) * 4, JSON, 400, "malformed-json"),
    ("invalid-utf8", "/v1/convert", b'{"rotation": "\xff\xfe"}', JSON, 400, "malformed-json"),
    ("empty-body", "/v1/convert", b"", JSON, 400, "malformed-json"),
    ("wrong-content-type", "/v1/convert", (Q % "1").encode(), "text/plain", 415,
     "unsupported-media-type"),
    ("no-content-type", "/v1/convert", (Q % "1").encode(), None, 415, "unsupported-media-type"),
    ("form-content-type", "/v1/convert", b"rotation=1", "application/x-www-form-urlencoded",
     415, "unsupported-media-type"),
    ("zero-quaternion", "/v1/convert", (Q % "0").encode(), JSON, 422, "zero-norm"),
    ("denormal-quaternion", "/v1/convert",
     b'{"rotation": {"type": "quaternion", "w": 5e-324, "x": -5e-324, "y": 0, "z": 1e-310}}',
     JSON, 422, "zero-norm"),
    ("zero-axis", "/v1/convert",
     b'{"rotation": {"type": "axis_angle", "axis": [0, 0, 0], "angle": 1}}', JSON, 422,
     "zero-norm"),
    ("overflowing-points", "/v1/rotate",
     b'{"rotation": {"type": "rotation_vector", "vector": [0, 0, 0.7]}, '
     b'"points": [[1.7e308, 1.7e308, 1.7e308]]}', JSON, 422, "non-finite-result"),
    ("singular-matrix", "/v1/convert", (M % "[[1, 0, 0], [0, 1, 0], [0, 0, 0]]").encode(), JSON,
     422, "singular-matrix"),
    ("reflecting-matrix", "/v1/convert", (M % "[[1, 0, 0], [0, 1, 0], [0, 0, -1]]").encode(),
     JSON, 422, "improper-rotation"),
    ("sheared-matrix", "/v1/convert", (M % "[[1, 0.3, 0], [0, 1, 0], [0, 0, 1]]").encode(), JSON,
     422, "not-orthogonal"),
    ("huge-matrix-entries", "/v1/convert",
     (M % "[[1e300, 0, 0], [0, 1e300, 0], [0, 0, 1e300]]").encode(), JSON, 422,
     "not-orthogonal"),
    ("invalid-sequence", "/v1/convert",
     b'{"rotation": {"type": "euler", "sequence": "xxz", "frame": "extrinsic", '
     b'"angles": [0, 0, 0]}}', JSON, 422, "validation-error"),
    ("unknown-rotation-type", "/v1/convert", b'{"rotation": {"type": "spinor"}}', JSON, 422,
     "validation-error"),
    ("unknown-field", "/v1/convert", (CARDAN % '"evil": 1').encode(), JSON, 422,
     "validation-error"),
    ("huge-batch", "/v1/convert", json.dumps({"rotations": [ROT] * 10_001}).encode(), JSON, 413,
     "limit-exceeded"),
    ("huge-compose", "/v1/compose", json.dumps({"rotations": [ROT] * 10_001}).encode(), JSON,
     413, "limit-exceeded"),
    ("body-over-limit", "/v1/rotate", b"[" * 2_000_001, JSON, 413, "body-too-large"),
    ("many-tiny-points", "/v1/rotate",
     b'{"rotation": {"type": "cardan", "angles": [0, 0, 0]}, "points": ['
     + b"[0,0,0]," * 240_000 + b"[0,0,0]]}", JSON, 413, "limit-exceeded"),
    ("huge-frame-count", "/v1/slerp",
     b'{"start": {"type": "cardan", "angles": [0, 0, 0]}, '
     b'"end": {"type": "cardan", "angles": [0, 0, 1]}, "frames": 1000000000}', JSON, 413,
     "limit-exceeded"),
    ("huge-frame-rate", "/v1/keyframes",
     b'{"keys": [{"time": 0, "rotation": {"type": "cardan", "angles": [0, 0, 0]}}, '
     b'{"time": 1, "rotation": {"type": "cardan", "angles": [0, 0, 1]}}], "frame_rate": 1e300}',
     JSON, 413, "limit-exceeded"),
    ("huge-step-count", "/v1/rigid-body",
     b'{"inertia": [1, 2, 3], "omega": [0, 0, 1], "dt": 0.01, "steps": 1000000000}', JSON, 413,
     "limit-exceeded"),
    ("negative-repeat", "/v1/trajectory",
     b'{"points": [[1, 0, 0]], "steps": [{"rotation": {"type": "cardan", "angles": [0, 0, 1]}, '
     b'"repeat": -1}]}', JSON, 422, "validation-error"),
    ("overflowing-rotation-vector", "/v1/convert",
     b'{"rotation": {"type": "rotation_vector", "vector": [1.7e308, 0, 1.7e308]}}', JSON, 422,
     "non-finite"),
    ("overflowing-angular-velocity", "/v1/integrate",
     b'{"omega": [1.7e308, 1.7e308, 0], "dt": 1, "steps": 1}', JSON, 422, "non-finite"),
    ("non-symmetric-inertia", "/v1/rigid-body",
     b'{"inertia": [[1, 0.5, 0], [0, 2, 0], [0, 0, 3]], "omega": [0, 0, 1], "dt": 0.01, '
     b'"steps": 1}', JSON, 422, "invalid-inertia"),
    ("sheared-4x4", "/v1/transform/decompose",
     b'{"matrix": [[1, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}', JSON, 422,
     "shear"),
    ("projective-4x4", "/v1/transform/apply",
     b'{"transform": {"type": "matrix", "matrix": [[1, 0, 0, 0.1], [0, 1, 0, 0], [0, 0, 1, 0], '
     b'[0, 0, 0, 1]]}, "points": [[1, 2, 3]]}', JSON, 422, "not-affine"),
    ("damaged-npy-header", "/v1/rotate?request=%7B%22rotation%22%3A%7B%22type%22%3A%22cardan"
     "%22%2C%22angles%22%3A%5B0%2C0%2C0%5D%7D%7D",
     b"\x93NUMPY\x01\x00v\x00{'descr': '<f8', 'fortran_order': False, 'shape': (4, 3\n, }"
     + b" " * 50 + b"\n" + bytes(96), "application/x-npy", 422, "invalid-array"),
    ("huge-compose-batches", "/v1/compose",
     json.dumps({"batches": [[ROT] * 5_001, [ROT] * 5_000]}).encode(), JSON, 413,
     "limit-exceeded"),
    ("huge-inverse-batch", "/v1/inverse", json.dumps({"rotations": [ROT] * 10_001}).encode(),
     JSON, 413, "limit-exceeded"),
    ("huge-mean", "/v1/mean", json.dumps({"rotations": [ROT] * 10_001}).encode(), JSON, 413,
     "limit-exceeded"),
    ("huge-random-count", "/v1/random", b'{"count": 1000000000000}', JSON, 413,
     "limit-exceeded"),
    ("huge-seed", "/v1/random", b'{"count": 1, "seed": ' + b"9" * 4000 + b"}", JSON, 422,
     "validation-error"),
    ("many-align-pairs", "/v1/align",
     json.dumps({"source": [[1, 0, 0]] * 1001, "target": [[1, 0, 0]] * 1001}).encode(), JSON,
     413, "limit-exceeded"),
    ("parallel-align-pairs", "/v1/align",
     b'{"source": [[1, 0, 0], [2, 0, 0]], "target": [[0, 1, 0], [0, 2, 0]]}', JSON, 422,
     "not-unique"),
    ("binary-quaternions-over-the-batch-limit", "/v1/convert?request=%7B%22to%22%3A%5B%22matrix"
     "%22%5D%7D", bytes(32 * 60_000), "application/octet-stream", 413, "limit-exceeded"),
    ("binary-zero-quaternions", "/v1/convert?request=%7B%7D", bytes(32 * 100),
     "application/octet-stream", 422, "zero-norm"),
    ("oblique-davenport-axes", "/v1/convert",
     b'{"rotation": {"type": "davenport", "axes": [[1, 0, 0], [1, 1, 0], [0, 0, 1]], '
     b'"frame": "extrinsic", "angles": [0, 0, 0]}}', JSON, 422, "invalid-davenport-axes"),
    ("oscillating-spline", "/v1/keyframes",
     json.dumps({"unit": "deg", "method": "spline", "times": [0.5], "keys": [
         {"time": t, "rotation": {"type": "cardan", "angles": a}} for t, a in
         zip([0, 0.02, 0.52, 1.02], [[0, 0, 0], [-150, 160, -10], [70, 160, 130],
                                     [-160, 0, -170]], strict=True)]}).encode(), JSON, 422,
     "spline-diverged"),
    ("unknown-route", "/v1/../../etc/passwd", b"{}", JSON, 404, "not-found"),
]  # fmt: skip


@pytest.fixture(scope="module")
def server() -> Iterator[Server]:
    with serve(max_body_bytes="2000000", max_points="1000", body_timeout="1") as s:
        yield s


@pytest.fixture(scope="module")
def client(server: Server) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=server.base, timeout=10) as c:
        yield c


def still_serving(client: httpx.Client) -> None:
    r = client.post("/v1/convert", json={"rotation": ROT, "to": ["quaternion"]})
    assert r.status_code == 200, r.text


@pytest.mark.parametrize(("name", "path", "body", "ctype", "status", "kind"), CASES,
                         ids=[c[0] for c in CASES])  # fmt: skip
def test_hostile_request_is_a_quick_problem(
    client: httpx.Client,
    name: str,
    path: str,
    body: bytes,
    ctype: str | None,
    status: int,
    kind: str,
) -> None:
    headers = {"content-type": ctype} if ctype else {}
    start = time.monotonic()
    r = client.post(path, content=body, headers=headers)
    elapsed = time.monotonic() - start
    assert r.status_code == status, r.text[:500]
    assert r.headers["content-type"] == "application/problem+json"
    problem = r.json()
    assert problem["type"] == f"/problems/{kind}"
    assert problem["status"] == status
    assert "Traceback" not in r.text and ".py" not in r.text
    assert elapsed < 1.0, f"{name} took {elapsed:.2f} s"  # a stall, not a speed target
    still_serving(client)


def test_chunked_body_over_the_limit(client: httpx.Client) -> None:
    def chunks() -> Iterator[bytes]:
        yield b'{"rotation": {"type": "cardan", "angles": [0, 0, 0]}, "points": ['
        for _ in range(30_000):
            yield b"[1.0, 2.0, 3.0]," * 10

    r = client.post("/v1/rotate", content=chunks(), headers={"content-type": JSON})
    assert r.status_code == 413
    assert r.json()["type"] == "/problems/body-too-large"
    still_serving(client)


def test_too_many_points(client: httpx.Client) -> None:
    r = client.post("/v1/rotate", json={"rotation": ROT, "points": [[0, 0, 0]] * 1001})
    assert r.status_code == 413
    assert r.json()["errors"][0]["loc"] == ["body", "points"]


def test_slow_body_gets_408_and_frees_the_worker(server: Server, client: httpx.Client) -> None:
    with socket.create_connection(("127.0.0.1", server.port), timeout=5) as s:
        s.sendall(b"POST /v1/convert HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                  b"Content-Length: 1000\r\n\r\n{\"rotation\":")  # fmt: skip
        start = time.monotonic()
        still_serving(client)  # other clients are served while this one dawdles
        raw = b""
        while b"request-timeout" not in raw and (chunk := s.recv(65536)):
            raw += chunk
        elapsed = time.monotonic() - start
    reply = raw.decode("latin-1")
    assert reply.startswith("HTTP/1.1 408"), reply[:200]
    assert "application/problem+json" in reply
    assert elapsed < 3
    still_serving(client)


def test_unsupported_methods_keep_allow(client: httpx.Client) -> None:
    for method in ("GET", "PUT", "DELETE", "PATCH"):
        r = client.request(method, "/v1/convert")
        assert r.status_code == 405
        assert r.headers["allow"] == "POST"
        assert r.headers["content-type"] == "application/problem+json"


def test_server_survived(server: Server, client: httpx.Client) -> None:
    still_serving(client)
    assert server.process.poll() is None
