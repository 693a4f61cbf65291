"""Points as binary bodies (.npy and raw float64) for /v1/rotate, /v1/transform/apply and
/v1/slerp: the same answers as JSON, and the same strictness."""

from __future__ import annotations

import io
import json
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient

from service.api.arrays import negotiate
from service.config import Settings
from service.main import create_app

from ..helpers import problem

NPY, RAW = "application/x-npy", "application/octet-stream"
POINTS = np.random.default_rng(31).normal(size=(50, 3)) * 10
ROTATION = {"type": "cardan", "angles": [0.3, -0.2, 1.1]}
REQUESTS: dict[str, dict[str, Any]] = {
    "/v1/rotate": {"rotation": ROTATION},
    "/v1/transform/apply": {"transform": {"type": "srt", "scale": [2, 1, 0.5], "rotation": ROTATION,
                                          "translation": [1, 2, 3]}},
    "/v1/slerp": {"start": {"type": "cardan", "angles": [0, 0, 0]}, "end": ROTATION, "frames": 4,
                  "to": ["quaternion"]},
}  # fmt: skip


def npy(a: np.ndarray, **kwargs: Any) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, a, **kwargs)
    return buffer.getvalue()


def send(client: TestClient, path: str, content: bytes, media: str = NPY, accept: str = NPY,
         request: dict[str, Any] | str | None = None) -> Any:  # fmt: skip
    fields = REQUESTS[path] if request is None else request
    params = {"request": fields if isinstance(fields, str) else json.dumps(fields)}
    return client.post(path, params=params, content=content,
                       headers={"content-type": media, "accept": accept})  # fmt: skip


def json_points(client: TestClient, path: str, points: np.ndarray) -> np.ndarray:
    r = client.post(path, json={**REQUESTS[path], "points": points.tolist()})
    assert r.status_code == 200, r.text
    body = r.json()
    if "frames" in body:
        return np.array([f["points"] for f in body["frames"]])
    return np.array(body["points"])


@pytest.mark.parametrize("path", list(REQUESTS))
@pytest.mark.parametrize(("media", "accept"), [(NPY, NPY), (RAW, RAW), (NPY, "application/json"),
                                               (RAW, NPY)])  # fmt: skip
def test_binary_equals_json(client: TestClient, path: str, media: str, accept: str) -> None:
    content = npy(POINTS) if media == NPY else POINTS.astype("<f8").tobytes()
    r = send(client, path, content, media, accept)
    assert r.status_code == 200, r.text
    expected = json_points(client, path, POINTS)
    if accept == "application/json":
        body = r.json()
        got = np.array(
            [f["points"] for f in body["frames"]] if "frames" in body else body["points"]
        )
    else:
        assert r.headers["content-type"] == accept
        got = np.load(io.BytesIO(r.content)) if accept == NPY else np.frombuffer(r.content, "<f8")
        assert json.loads(r.headers["x-conventions"])["vectors"] == "row"
    np.testing.assert_array_equal(got.reshape(expected.shape), expected)


def test_npy_layouts_are_all_read(client: TestClient) -> None:
    expected = json_points(client, "/v1/rotate", POINTS)
    for variant in (np.asfortranarray(POINTS), POINTS.astype(">f8")):
        r = send(client, "/v1/rotate", npy(variant))
        assert r.status_code == 200, r.text
        np.testing.assert_array_equal(np.load(io.BytesIO(r.content)), expected)
    empty = send(client, "/v1/rotate", npy(np.zeros((0, 3))))
    assert np.load(io.BytesIO(empty.content)).shape == (0, 3)


@pytest.mark.parametrize(
    ("content", "media", "kind"),
    [
        (npy(POINTS)[:-8], NPY, "invalid-array"),
        (b"not an array at all", NPY, "invalid-array"),
        (npy(POINTS)[:20], NPY, "invalid-array"),
        (npy(POINTS.astype(np.float32)), NPY, "invalid-array"),
        (npy(POINTS.astype(np.int64)), NPY, "invalid-array"),
        (npy(POINTS[:, :2]), NPY, "invalid-array"),
        (npy(POINTS.ravel()), NPY, "invalid-array"),
        (npy(np.array([{"a": 1}], dtype=object), allow_pickle=True), NPY, "invalid-array"),
        (npy(np.array([[1.0, np.nan, 0]])), NPY, "non-finite"),
        (npy(np.array([[1.0, 0, 0], [np.inf, 0, 0]])), NPY, "non-finite"),
        (POINTS.tobytes()[:-8], RAW, "invalid-array"),
        (np.array([1.0, 2, 3, np.nan, 5, 6]).tobytes(), RAW, "non-finite"),
    ],
)
def test_bad_arrays_are_422_problems(client: TestClient, content: bytes, media: str,
                                     kind: str) -> None:  # fmt: skip
    body = problem(send(client, "/v1/rotate", content, media), 422, kind)
    assert body["errors"][0]["loc"][0] == "body"


def test_non_finite_point_is_located(client: TestClient) -> None:
    bad = POINTS.copy()
    bad[7, 2] = np.nan
    body = problem(send(client, "/v1/rotate", npy(bad)), 422, "non-finite")
    assert body["errors"][0]["loc"] == ["body", "points", 7]


def test_the_request_parameter(client: TestClient) -> None:
    r = client.post("/v1/rotate", content=npy(POINTS), headers={"content-type": NPY})
    body = problem(r, 422, "missing-request-fields")
    assert body["errors"][0]["loc"] == ["query", "request"]
    problem(send(client, "/v1/rotate", npy(POINTS), request='{"rotation": '), 400,
            "malformed-json")  # fmt: skip
    body = problem(send(client, "/v1/rotate", npy(POINTS), request={"points": [], **REQUESTS[
        "/v1/rotate"]}), 422, "validation-error")  # fmt: skip
    assert body["errors"][0]["loc"] == ["query", "request", "points"]
    body = problem(send(client, "/v1/rotate", npy(POINTS), request={"rotation": {
        "type": "cardan", "angles": [0, 0]}}), 422, "validation-error")  # fmt: skip
    assert body["errors"][0]["loc"] == ["query", "request", "rotation", "angles", 2]
    body = problem(send(client, "/v1/rotate", npy(POINTS), request={"rotation": {
        "type": "quaternion", "w": 0, "x": 0, "y": 0, "z": 0}}), 422, "zero-norm")  # fmt: skip


def test_a_request_parameter_next_to_a_json_body_is_checked(client: TestClient) -> None:
    body = {**REQUESTS["/v1/rotate"], "points": POINTS.tolist()}
    good = client.post(
        "/v1/rotate", json=body, params={"request": json.dumps(REQUESTS["/v1/rotate"])}
    )
    assert good.status_code == 200
    r = client.post("/v1/rotate", json=body, params={"request": '{"rotation": 1}'})
    problem(r, 422, "validation-error")


def test_limits_and_overflow(small_client: TestClient, client: TestClient) -> None:
    problem(send(small_client, "/v1/rotate", npy(POINTS)), 413, "limit-exceeded")
    huge = np.full((2, 3), 1.7e308)
    problem(send(client, "/v1/rotate", npy(huge)), 422, "non-finite-result")
    problem(send(client, "/v1/rotate", npy(huge), accept="application/json"), 422,
            "non-finite-result")  # fmt: skip


def test_finite_values_whose_sum_overflows_are_answered(client: TestClient) -> None:
    """The finiteness checks of a binary body and of a result may start from a sum, which
    overflows for these finite values: they must then look at the values themselves."""
    big = np.full((4, 3), 1e308)
    identity = {"rotation": {"type": "quaternion", "w": 1, "x": 0, "y": 0, "z": 0}}
    r = send(client, "/v1/rotate", npy(big), request=identity)
    assert r.status_code == 200, r.text
    np.testing.assert_array_equal(np.load(io.BytesIO(r.content)), big)
    r = client.post("/v1/rotate", json={**identity, "points": big.tolist()})
    assert r.status_code == 200, r.text
    assert r.json()["points"] == big.tolist()


def test_binary_only_where_arrays_are(client: TestClient) -> None:
    r = client.post("/v1/compose", content=npy(POINTS), headers={"content-type": NPY})
    problem(r, 415, "unsupported-media-type")
    assert r.headers["accept-post"] == "application/json"
    r = client.post("/v1/rotate", content=b"x", headers={"content-type": "text/csv"})
    problem(r, 415, "unsupported-media-type")
    assert NPY in r.headers["accept-post"]


@pytest.mark.parametrize(
    ("accept", "chosen"),
    [("", None), ("*/*", None), ("application/json", None), (NPY, NPY), (RAW, RAW),
     (f"{NPY};q=0, application/json", None), (f"{NPY}; q=0.5", NPY),
     (f"application/json, {NPY}", None), (f"text/html, {RAW}", RAW)],
)  # fmt: skip
def test_accept_negotiation(accept: str, chosen: str | None) -> None:
    assert negotiate(accept) == chosen


def test_large_bodies_take_the_thread_pool_path() -> None:
    with TestClient(create_app(Settings(inline_max_bytes=0))) as c:
        expected = json_points(c, "/v1/rotate", POINTS)
        r = send(c, "/v1/rotate", npy(POINTS))
        np.testing.assert_array_equal(np.load(io.BytesIO(r.content)), expected)
        problem(c.post("/v1/rotate", content=b"{", headers={"content-type": "application/json"}),
                400, "malformed-json")  # fmt: skip


@pytest.fixture(scope="module")
def spec(client: TestClient) -> dict[str, Any]:
    out: dict[str, Any] = client.get("/openapi.json").json()
    return out


@pytest.mark.parametrize("path", list(REQUESTS))
def test_binary_is_documented(spec: dict[str, Any], path: str) -> None:
    op = spec["paths"][path]["post"]
    assert {NPY, RAW} <= set(op["requestBody"]["content"])
    assert {NPY, RAW} <= set(op["responses"]["200"]["content"])
    (param,) = [p for p in op["parameters"] if p["name"] == "request"]
    ref = param["content"]["application/json"]["schema"]["$ref"]
    fields = spec["components"]["schemas"][ref.rsplit("/", 1)[1]]
    assert "points" not in fields["properties"]
    assert "--data-binary @points.npy" in op["description"]


@pytest.mark.parametrize("path", ["/v1/rotate", "/v1/transform/apply"])
def test_large_point_sets_through_every_path(client: TestClient, path: str) -> None:
    """Above 4 x BLOCK points the core takes its large-batch routes (blocks, einsum): the API
    must serve those results as JSON and binary alike."""
    points = np.random.default_rng(32).normal(size=(40_000, 3))
    expected = json_points(client, path, points[:1000])
    for media, accept in ((NPY, NPY), (NPY, "application/json")):
        r = send(client, path, npy(points), media, accept)
        assert r.status_code == 200, r.text[:300]
        got = np.load(io.BytesIO(r.content)) if accept == NPY else np.array(r.json()["points"])
        assert got.shape == (40_000, 3)
        np.testing.assert_allclose(got[:1000], expected, rtol=0, atol=1e-12)
    r = client.post(path, json={**REQUESTS[path], "points": points.tolist()})
    assert r.status_code == 200, r.text[:300]
    np.testing.assert_allclose(np.array(r.json()["points"])[:1000], expected, rtol=0, atol=1e-12)


def test_damaged_npy_headers_never_fail_the_server() -> None:
    """A bounded, seeded mutation fuzz of .npy headers (the reviewer found a TokenError 500):
    every damaged array decodes or is an ApiError, nothing else."""
    from service.api.arrays import NPY as NPY_TYPE
    from service.api.arrays import decode
    from service.api.errors import ApiError

    good = npy(POINTS[:4])
    rng = np.random.default_rng(34)
    alphabet = np.frombuffer(b"(),:'{}[] \n0123456789-.e<>f8TrueFalse\x00\xff", dtype=np.uint8)
    statuses: set[int] = set()
    for _ in range(3000):
        raw = bytearray(good)
        for position in rng.integers(0, 128, size=rng.integers(1, 4)):
            raw[position] = int(rng.choice(alphabet))
        try:
            points = decode(bytes(raw), NPY_TYPE)
        except ApiError as exc:
            statuses.add(exc.status)
        else:
            assert points.shape[1:] == (3,) and points.dtype == np.float64
    assert statuses == {422}


def test_binary_slerp_without_points_answers_an_empty_array(client: TestClient) -> None:
    r = client.post("/v1/slerp", json=REQUESTS["/v1/slerp"], headers={"accept": NPY})
    assert r.status_code == 200, r.text
    assert np.load(io.BytesIO(r.content)).shape == (4, 0, 3)


def test_nan_in_the_request_parameter_is_a_located_422(client: TestClient) -> None:
    r = send(client, "/v1/rotate", npy(POINTS),
             request='{"rotation": {"type": "cardan", "angles": [0, NaN, 0]}}')  # fmt: skip
    body = problem(r, 422, "validation-error")
    assert body["errors"][0]["loc"] == ["query", "request", "rotation", "angles", 1]
    assert "query.request.rotation" in body["detail"]


def test_convert_offloads_smaller_bodies_than_the_rest(monkeypatch: pytest.MonkeyPatch) -> None:
    """/v1/convert sets its own, lower threshold (16 KiB); the answer is the same either way."""
    from service.api import routing

    calls: list[str] = []
    real = routing.run_in_threadpool  # type: ignore[attr-defined]

    async def counting(func: Any, *args: Any) -> Any:
        calls.append(getattr(func, "__qualname__", "work"))
        return await real(func, *args)

    monkeypatch.setattr(routing, "run_in_threadpool", counting)
    rotations = [{"type": "rotation_vector", "vector": [0.001 * i, 0.2, -0.1]} for i in range(600)]
    big = {"rotations": rotations, "to": ["quaternion"]}
    small = {"rotations": rotations[:100], "to": ["quaternion"]}
    assert len(json.dumps(small)) < 16 * 1024 < len(json.dumps(big)) < 256 * 1024
    with TestClient(create_app(Settings(access_log=False))) as c:
        answers = [c.post("/v1/convert", json=b).json() for b in (big, small)]
        points = {**REQUESTS["/v1/rotate"], "points": POINTS.tolist()}  # ~3 KB: inline
        assert c.post("/v1/rotate", json=points).status_code == 200
    assert len(calls) == 1  # only the big convert batch
    assert "rotations" in answers[0]
    assert answers[1]["rotations"] == answers[0]["rotations"][:100]


@pytest.mark.parametrize("path", list(REQUESTS))
@pytest.mark.parametrize("rows", [b"True", b"False"])
def test_a_boolean_in_the_npy_shape_is_an_invalid_array(
    client: TestClient, path: str, rows: bytes
) -> None:
    """literal_eval reads (True, 3) as a shape; it once reached NumPy's reshape (a 500)."""
    header = b"{'descr': '<f8', 'fortran_order': False, 'shape': (" + rows + b", 3), }"
    header = header.ljust(117) + b"\n"
    data = b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header + bytes(24)
    body = problem(send(client, path, data), 422, "invalid-array")
    assert "shape" in body["detail"]


def test_the_fast_npy_header_path_agrees_with_numpy(client: TestClient) -> None:
    """The header numpy.save writes is parsed without NumPy's reader; any other valid header
    (version 2.0, Fortran order, big-endian) goes through NumPy's, with the same answer."""
    expected = send(client, "/v1/rotate", npy(POINTS), accept="application/json").json()
    from numpy.lib import format as npy_format

    for variant in (np.asfortranarray(POINTS), POINTS.astype(">f8")):
        assert (
            send(client, "/v1/rotate", npy(variant), accept="application/json").json() == expected
        )
    buffer = io.BytesIO()
    npy_format.write_array(buffer, POINTS, version=(2, 0))
    assert (
        send(client, "/v1/rotate", buffer.getvalue(), accept="application/json").json() == expected
    )
    answer = send(client, "/v1/rotate", npy(POINTS))
    assert answer.content[:128] == npy(np.zeros((50, 3)))[:128]  # numpy.save's own header
    np.testing.assert_array_equal(np.load(io.BytesIO(answer.content)), expected["points"])
