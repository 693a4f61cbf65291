"""Element by element: /v1/compose batches, /v1/inverse, /v1/rotate with `rotations`,
/v1/relative with `starts`/`ends`, and binary quaternion batches for /v1/convert; against scipy."""

from __future__ import annotations

import io
import json
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation

from ..helpers import (
    from_scipy,
    mirror_points,
    mirror_quaternion,
    post_ok,
    problem,
    random_quaternions,
    rotation_distance,
    to_scipy,
)

NPY = "application/x-npy"


def as_rotation(q: np.ndarray) -> dict[str, Any]:
    return {"type": "quaternion", **dict(zip("wxyz", map(float, q), strict=True))}


def quats(rotations: list[dict[str, Any]]) -> np.ndarray:
    return np.array([[r["quaternion"][k] for k in "wxyz"] for r in rotations])


A, B, C = random_quaternions(5, 51), random_quaternions(5, 52), random_quaternions(1, 53)


@pytest.mark.parametrize("frame", ["world", "body"])
def test_compose_batches_match_scipy(client: TestClient, frame: str) -> None:
    batches = [
        [as_rotation(q) for q in A],
        [as_rotation(q) for q in C],
        [as_rotation(q) for q in B],
    ]
    out = post_ok(
        client,
        "/v1/compose",
        {"batches": batches, "frame": frame, "preset": "scipy", "to": ["quaternion"]},
    )
    a, b, c = to_scipy(A), to_scipy(B), to_scipy(C)
    # scipy's p * q applies q first: "a, then c, then b" about the world axes is b * c * a
    expected = b * c * a if frame == "world" else a * c * b
    assert rotation_distance(quats(out["rotations"]), from_scipy(expected)).max() < 1e-15
    assert out["frame"] == frame
    # each item equals the single compose of its column
    i = 3
    single = post_ok(
        client,
        "/v1/compose",
        {
            "rotations": [batches[0][i], batches[1][0], batches[2][i]],
            "frame": frame,
            "to": ["quaternion"],
        },
    )
    assert (
        rotation_distance(quats([single["rotation"]]), quats(out["rotations"])[i : i + 1]) < 1e-15
    )


def test_compose_batch_of_all_ones_and_one_list(client: TestClient) -> None:
    out = post_ok(
        client,
        "/v1/compose",
        {"batches": [[as_rotation(C[0])], [as_rotation(C[0])]], "to": ["quaternion"]},
    )
    assert len(out["rotations"]) == 1
    assert rotation_distance(quats(out["rotations"]), from_scipy(to_scipy(C) * to_scipy(C))) < 1e-15
    out = post_ok(
        client, "/v1/compose", {"batches": [[as_rotation(q) for q in A]], "to": ["quaternion"]}
    )
    assert rotation_distance(quats(out["rotations"]), A).max() < 1e-15


@pytest.mark.parametrize(
    ("body", "status", "type_", "loc"),
    [
        (
            {
                "batches": [
                    [{"type": "cardan", "angles": [0, 0, 0]}] * 2,
                    [{"type": "cardan", "angles": [0, 0, 0]}] * 3,
                ]
            },
            422,
            "length-mismatch",
            ["body", "batches", 0],
        ),
        (
            {
                "batches": [
                    [{"type": "cardan", "angles": [0, 0, 0]}],
                    [{"type": "axis_angle", "axis": [0, 0, 0], "angle": 1}],
                ]
            },
            422,
            "zero-norm",
            ["body", "batches", 1, 0, "axis"],
        ),
        ({"batches": [[]]}, 422, "validation-error", ["body", "batches", 0]),
        ({"batches": []}, 422, "validation-error", ["body", "batches"]),
        (
            {
                "batches": [[{"type": "cardan", "angles": [0, 0, 0]}]],
                "rotations": [{"type": "cardan", "angles": [0, 0, 0]}],
            },
            422,
            "validation-error",
            ["body", "batches"],
        ),
        ({}, 422, "validation-error", ["body", "rotations"]),
    ],
)
def test_compose_batch_errors(
    client: TestClient, body: dict[str, Any], status: int, type_: str, loc: list[Any]
) -> None:
    error = problem(client.post("/v1/compose", json=body), status, type_)
    assert error["errors"][0]["loc"] == loc


def test_batch_limits_count_every_rotation(small_client: TestClient) -> None:
    """small_client allows 3 rotations: 2 + 2 in batches are too many, before any work."""
    one = {"type": "cardan", "angles": [0, 0, 0]}
    assert small_client.post("/v1/compose", json={"batches": [[one] * 2, [one]]}).is_success
    error = problem(
        small_client.post("/v1/compose", json={"batches": [[one] * 2, [one] * 2]}),
        413,
        "limit-exceeded",
    )
    assert error["errors"][0]["loc"] == ["body", "batches"]
    for path, body, loc in (
        ("/v1/inverse", {"rotations": [one] * 4}, ["body", "rotations"]),
        ("/v1/rotate", {"rotations": [one] * 4, "points": [[1, 0, 0]]}, ["body", "rotations"]),
        ("/v1/relative", {"starts": [one] * 2, "ends": [one] * 2}, ["body", "starts"]),
    ):
        error = problem(small_client.post(path, json=body), 413, "limit-exceeded")
        assert error["errors"][0]["loc"] == loc, path


def test_inverse_single_and_batch_match_scipy(client: TestClient) -> None:
    out = post_ok(
        client,
        "/v1/inverse",
        {"rotations": [as_rotation(q) for q in A], "to": ["quaternion", "matrix"]},
    )
    expected = to_scipy(A).inv()
    assert rotation_distance(quats(out["rotations"]), from_scipy(expected)).max() < 1e-15
    # row convention: the inverse's matrix is the transpose of the rotation's
    for r, q in zip(out["rotations"], A, strict=True):
        np.testing.assert_allclose(r["matrix"], to_scipy(q).as_matrix(), atol=1e-15)
    one = post_ok(client, "/v1/inverse", {"rotation": as_rotation(A[0]), "to": ["quaternion"]})
    assert rotation_distance(quats([one["rotation"]]), from_scipy(expected[:1])) < 1e-15
    assert set(one) == {"rotation", "conventions"}


def test_inverse_in_mirrored_coordinates(client: TestClient) -> None:
    out = post_ok(
        client,
        "/v1/inverse",
        {"rotation": as_rotation(A[1]), "to": ["quaternion"], "output_handedness": "right"},
    )
    expected = mirror_quaternion(from_scipy(to_scipy(A[1]).inv()))
    assert rotation_distance(quats([out["rotation"]]), expected[None]) < 1e-15


def test_inverse_errors(client: TestClient) -> None:
    zero = {"type": "quaternion", "w": 0, "x": 0, "y": 0, "z": 0}
    good = {"type": "cardan", "angles": [0, 0, 0]}
    error = problem(client.post("/v1/inverse", json={"rotations": [good, zero]}), 422, "zero-norm")
    assert error["errors"][0]["loc"] == ["body", "rotations", 1]
    error = problem(
        client.post("/v1/inverse", json={"rotation": good, "rotations": [good]}),
        422,
        "validation-error",
    )
    assert error["errors"][0]["loc"] == ["body", "rotations"]


def test_rotate_paired_and_broadcast_match_scipy(client: TestClient) -> None:
    points = np.random.default_rng(54).normal(size=(5, 3)) * 10
    rotations = [as_rotation(q) for q in A]
    out = post_ok(client, "/v1/rotate", {"rotations": rotations, "points": points.tolist()})
    np.testing.assert_allclose(out["points"], to_scipy(A).apply(points), atol=1e-13)
    one_point = post_ok(client, "/v1/rotate", {"rotations": rotations, "points": [[1, 2, 3]]})
    np.testing.assert_allclose(one_point["points"], to_scipy(A).apply([1, 2, 3]), atol=1e-14)
    one_rotation = post_ok(
        client, "/v1/rotate", {"rotations": rotations[:1], "points": points.tolist()}
    )
    np.testing.assert_allclose(one_rotation["points"], to_scipy(A[0]).apply(points), atol=1e-13)
    # in the mirrored output coordinates, and whichever vectors convention
    mirrored = post_ok(
        client,
        "/v1/rotate",
        {
            "rotations": rotations,
            "points": points.tolist(),
            "output_handedness": "right",
            "vectors": "column",
        },
    )
    np.testing.assert_allclose(
        mirrored["points"], mirror_points(to_scipy(A).apply(points)), atol=1e-13
    )


def test_rotate_rotations_with_binary_points(client: TestClient) -> None:
    points = np.random.default_rng(55).normal(size=(5, 3))
    buffer = io.BytesIO()
    np.save(buffer, points)
    request = {"rotations": [as_rotation(q) for q in A]}
    r = client.post(
        "/v1/rotate",
        params={"request": json.dumps(request)},
        content=buffer.getvalue(),
        headers={"content-type": NPY, "accept": NPY},
    )
    assert r.status_code == 200, r.text
    np.testing.assert_allclose(
        np.load(io.BytesIO(r.content)), to_scipy(A).apply(points), atol=1e-14
    )


def test_rotate_length_mismatch(client: TestClient) -> None:
    body = {"rotations": [as_rotation(q) for q in A[:2]], "points": [[1, 0, 0]] * 3}
    error = problem(client.post("/v1/rotate", json=body), 422, "length-mismatch")
    assert error["errors"][0]["loc"] == ["body", "points"]
    error = problem(
        client.post("/v1/rotate", json={"points": [[1, 0, 0]]}), 422, "validation-error"
    )
    assert error["errors"][0]["loc"] == ["body", "rotation"]


@pytest.mark.parametrize("frame", ["world", "body"])
def test_relative_pairs_match_scipy(client: TestClient, frame: str) -> None:
    out = post_ok(
        client,
        "/v1/relative",
        {
            "starts": [as_rotation(q) for q in A],
            "ends": [as_rotation(q) for q in B],
            "frame": frame,
            "to": ["quaternion"],
        },
    )
    a, b = to_scipy(A), to_scipy(B)
    expected = b * a.inv() if frame == "world" else a.inv() * b
    assert rotation_distance(quats(out["rotations"]), from_scipy(expected)).max() < 1e-15
    np.testing.assert_allclose(out["angles"], (b * a.inv()).magnitude(), atol=1e-15)
    assert set(out) == {"rotations", "angles", "frame", "conventions"}


@pytest.mark.parametrize(
    ("body", "type_", "loc"),
    [
        (
            {
                "starts": [{"type": "cardan", "angles": [0, 0, 0]}] * 2,
                "ends": [{"type": "cardan", "angles": [0, 0, 0]}],
            },
            "length-mismatch",
            ["body", "ends"],
        ),
        (
            {"starts": [{"type": "cardan", "angles": [0, 0, 0]}]},
            "validation-error",
            ["body", "ends"],
        ),
        ({"start": {"type": "cardan", "angles": [0, 0, 0]}}, "validation-error", ["body", "end"]),
        ({}, "validation-error", ["body", "start"]),
        (
            {
                "start": {"type": "cardan", "angles": [0, 0, 0]},
                "end": {"type": "cardan", "angles": [0, 0, 0]},
                "ends": [{"type": "cardan", "angles": [0, 0, 0]}],
            },
            "validation-error",
            ["body", "ends"],
        ),
        (
            {
                "starts": [{"type": "cardan", "angles": [0, 0, 0]}],
                "ends": [{"type": "quaternion", "w": 0, "x": 0, "y": 0, "z": 0}],
            },
            "zero-norm",
            ["body", "ends", 0],
        ),
    ],
)
def test_relative_pair_errors(
    client: TestClient, body: dict[str, Any], type_: str, loc: list[Any]
) -> None:
    error = problem(client.post("/v1/relative", json=body), 422, type_)
    assert error["errors"][0]["loc"] == loc


# --- binary quaternion batches ---------------------------------------------------------------


def npy(a: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, a)
    return buffer.getvalue()


def send(
    client: TestClient,
    content: bytes,
    request: dict[str, Any] | None,
    accept: str = NPY,
    media: str = NPY,
) -> Any:
    params = {} if request is None else {"request": json.dumps(request)}
    return client.post(
        "/v1/convert",
        params=params,
        content=content,
        headers={"content-type": media, "accept": accept},
    )


Q = random_quaternions(40, 56) * np.random.default_rng(57).uniform(0.5, 3, size=(40, 1))


@pytest.mark.parametrize(
    ("form", "shape", "expected"),
    [
        ("quaternion", (40, 4), lambda r: from_scipy(r) * np.sign(from_scipy(r)[:, :1])),
        ("matrix", (40, 3, 3), lambda r: r.as_matrix()),
        ("cardan", (40, 3), lambda r: r.as_euler("xyz")),
        ("rotation_vector", (40, 3), lambda r: r.as_rotvec()),
        ("mrp", (40, 3), lambda r: r.as_mrp()),
        (
            "axis_angle",
            (40, 4),
            lambda r: np.concatenate(
                [r.as_rotvec() / r.magnitude()[:, None], r.magnitude()[:, None]], axis=1
            ),
        ),
    ],
)
def test_binary_quaternions_in_one_form_out(
    client: TestClient, form: str, shape: tuple[int, ...], expected: Any
) -> None:
    """An (n, 4) .npy of (w, x, y, z), any lengths, in scipy's conventions: one form back as one
    array, the same numbers as the JSON answer."""
    request = {"preset": "scipy", "to": [form]}
    r = send(client, npy(Q), request)
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == NPY
    got = np.load(io.BytesIO(r.content))
    assert got.shape == shape
    np.testing.assert_allclose(got, expected(to_scipy(Q)), atol=1e-14)
    assert json.loads(r.headers["x-conventions"])["vectors"] == "column"
    as_json = send(client, npy(Q), request, accept="application/json").json()["rotations"]
    value = [row[form] for row in as_json]
    if form == "axis_angle":
        value = [[*v["axis"], v["angle"]] for v in value]
    elif form == "cardan":
        value = [v["angles"] for v in value]
    elif form == "quaternion":
        value = [[v[k] for k in "wxyz"] for v in value]
    np.testing.assert_array_equal(got, np.array(value))
    raw = send(
        client,
        Q.astype("<f8").tobytes(),
        request,
        media="application/octet-stream",
        accept="application/octet-stream",
    )
    np.testing.assert_array_equal(np.frombuffer(raw.content, "<f8").reshape(shape), got)


def test_binary_ypr_answer_is_yaw_pitch_roll(client: TestClient) -> None:
    """`ypr` as the one form of a binary answer: (n, 3) of yaw, pitch, roll, the JSON answer's
    numbers (it was a 500), for JSON and binary requests alike."""
    request = {"preset": "directx", "to": ["ypr"], "unit": "deg"}
    as_json = send(client, npy(Q), request, accept="application/json").json()["rotations"]
    expected = np.array([[r["ypr"][k] for k in ("yaw", "pitch", "roll")] for r in as_json])
    r = send(client, npy(Q), request)
    assert r.status_code == 200, r.text
    np.testing.assert_array_equal(np.load(io.BytesIO(r.content)), expected)
    one = client.post(
        "/v1/convert",
        json={**request, "rotation": as_rotation(Q[0])},
        headers={"accept": NPY},
    )
    assert one.status_code == 200, one.text
    np.testing.assert_array_equal(np.load(io.BytesIO(one.content)), expected[:1])
    # an Unreal FRotator's signs: pitch and roll as Unreal writes them
    unreal = {"preset": "unreal", "to": ["ypr"]}
    got = np.load(io.BytesIO(send(client, npy(Q), unreal).content))
    json_ypr = send(client, npy(Q), unreal, accept="application/json").json()["rotations"]
    np.testing.assert_array_equal(got[:, 1], [r["ypr"]["pitch"] for r in json_ypr])


def test_binary_batch_with_davenport_and_euler_conventions(client: TestClient) -> None:
    request = {
        "to": ["davenport"],
        "unit": "deg",
        "davenport": {"axes": [[0, 0, 1], [1, 0, 0], [0, 0, 1]], "frame": "intrinsic"},
    }
    got = np.load(io.BytesIO(send(client, npy(Q), request).content))
    # left-handed row input: the same rotations as scipy's, mirrored (the defaults are dxlib's)
    json_answer = post_ok(
        client, "/v1/convert", {**request, "rotations": [as_rotation(q) for q in Q]}
    )["rotations"]
    np.testing.assert_allclose(got, [r["davenport"]["angles"] for r in json_answer], atol=1e-12)
    request = {"to": ["euler"], "euler": {"sequence": "zyx", "frame": "intrinsic"}}
    got = np.load(io.BytesIO(send(client, npy(Q), request).content))
    np.testing.assert_allclose(got, to_scipy(Q).as_euler("ZYX"), atol=1e-14)  # no mirror: same


def test_binary_batch_json_answer_and_mirror(client: TestClient) -> None:
    r = send(
        client,
        npy(Q),
        {"to": ["quaternion"], "output_handedness": "right"},
        accept="application/json",
    )
    assert r.status_code == 200, r.text
    got = quats(r.json()["rotations"])
    assert rotation_distance(got, mirror_quaternion(Q)).max() < 1e-15


@pytest.mark.parametrize(
    ("content", "request_", "accept", "status", "type_", "loc"),
    [
        (
            npy(Q),
            {"to": ["quaternion", "matrix"]},
            NPY,
            422,
            "validation-error",
            ["query", "request", "to"],
        ),
        (npy(Q), {}, NPY, 422, "validation-error", ["query", "request", "to"]),
        (npy(Q[:, :3]), {"to": ["matrix"]}, NPY, 422, "invalid-array", ["body"]),
        (
            npy(np.vstack([Q[:3], np.zeros((1, 4))])),
            {"to": ["matrix"]},
            NPY,
            422,
            "zero-norm",
            ["body", "rotations", 3],
        ),
        (
            npy(np.vstack([Q[:3], [[np.nan, 0, 0, 1]]])),
            {"to": ["matrix"]},
            NPY,
            422,
            "non-finite",
            ["body", "rotations", 3],
        ),
        (npy(Q), None, NPY, 422, "missing-request-fields", ["query", "request"]),
        (
            npy(Q),
            {"rotation": {"type": "cardan", "angles": [0, 0, 0]}},
            "application/json",
            422,
            "validation-error",
            ["query", "request", "rotations"],
        ),
        (
            npy(Q),
            {"rotations": []},
            "application/json",
            422,
            "validation-error",
            ["query", "request", "rotations"],
        ),
        # the checks of the conventions, which run after the schema's (they said "body")
        (npy(Q), {"to": ["ypr"]}, NPY, 422, "no-ypr", ["query", "request", "to", 0]),
        (
            npy(Q),
            {"axes": "RRR"},
            "application/json",
            422,
            "invalid-axes",
            ["query", "request", "axes"],
        ),
        (
            npy(Q),
            {"axes": "RUF", "handedness": "right"},
            "application/json",
            422,
            "conflicting-handedness",
            ["query", "request", "handedness"],
        ),
        (
            npy(Q),
            {
                "to": ["davenport"],
                "davenport": {"axes": [[1, 0, 0], [1, 0, 0], [0, 0, 1]], "frame": "intrinsic"},
            },
            NPY,
            422,
            "invalid-davenport-axes",
            ["query", "request", "davenport", "axes"],
        ),
        # no rotations at all, as a JSON `rotations: []` is refused
        (
            npy(np.empty((0, 4))),
            {"to": ["matrix"]},
            NPY,
            422,
            "validation-error",
            ["body", "rotations"],
        ),
    ],
)
def test_binary_batch_errors(
    client: TestClient,
    content: bytes,
    request_: dict[str, Any] | None,
    accept: str,
    status: int,
    type_: str,
    loc: list[Any],
) -> None:
    error = problem(send(client, content, request_, accept=accept), status, type_)
    assert error["errors"][0]["loc"] == loc


def test_binary_batch_limit(small_client: TestClient) -> None:
    problem(send(small_client, npy(Q), {"to": ["matrix"]}), 413, "limit-exceeded")
    ok = send(small_client, npy(Q[:3]), {"to": ["matrix"]})
    assert np.load(io.BytesIO(ok.content)).shape == (3, 3, 3)


def test_json_batch_with_a_binary_answer(client: TestClient) -> None:
    r = client.post(
        "/v1/convert",
        json={"rotations": [as_rotation(q) for q in Q[:3]], "to": ["matrix"], "vectors": "column"},
        headers={"accept": NPY},
    )
    assert r.headers["content-type"] == NPY
    got = np.load(io.BytesIO(r.content))
    # the numbers of a quaternion's column matrix are scipy's in either handedness
    np.testing.assert_allclose(got, to_scipy(Q[:3]).as_matrix(), atol=1e-15)
    one = client.post(
        "/v1/convert",
        json={"rotation": as_rotation(Q[0]), "to": ["quaternion"]},
        headers={"accept": NPY},
    )
    assert np.load(io.BytesIO(one.content)).shape == (1, 4)
    error = problem(
        client.post("/v1/convert", json={"rotation": as_rotation(Q[0])}, headers={"accept": NPY}),
        422,
        "validation-error",
    )
    assert error["errors"][0]["loc"] == ["body", "to"]


def test_binary_convert_is_documented(client: TestClient) -> None:
    op = client.get("/openapi.json").json()["paths"]["/v1/convert"]["post"]
    assert {NPY, "application/octet-stream"} <= set(op["requestBody"]["content"])
    assert {NPY, "application/octet-stream"} <= set(op["responses"]["200"]["content"])
    assert "(n, 3, 3)" in op["description"] and "w x y z" in op["description"]
    assert any(p["name"] == "request" for p in op["parameters"])


def test_rotation_vectors_as_scipy_in_a_batch(client: TestClient) -> None:
    r = Rotation.from_rotvec(np.random.default_rng(58).normal(size=(4, 3)))
    out = post_ok(
        client,
        "/v1/inverse",
        {
            "preset": "scipy",
            "to": ["rotation_vector"],
            "rotations": [{"type": "rotation_vector", "vector": v.tolist()} for v in r.as_rotvec()],
        },
    )
    np.testing.assert_allclose(
        [x["rotation_vector"] for x in out["rotations"]], r.inv().as_rotvec(), atol=1e-15
    )
