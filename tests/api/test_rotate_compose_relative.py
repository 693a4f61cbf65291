"""POST /v1/rotate, /v1/compose and /v1/relative."""

from __future__ import annotations

import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation

from ..helpers import post_ok, problem, rotation_distance


def quat(d: dict[str, float]) -> np.ndarray:
    return np.array([d["w"], d["x"], d["y"], d["z"]])


def test_rotate_matches_scipy_and_ignores_the_matrix_convention(client: TestClient) -> None:
    rng = np.random.default_rng(3)
    points = rng.normal(size=(500, 3)) * 100
    ref = Rotation.from_rotvec([0.3, -1.2, 2.0])
    col = ref.as_matrix()
    expected = ref.apply(points)
    for vectors, M in (("column", col), ("row", col.T)):
        body = {"vectors": vectors, "points": points.tolist(),
                "rotation": {"type": "matrix", "matrix": M.tolist()}}  # fmt: skip
        out = post_ok(client, "/v1/rotate", body)
        np.testing.assert_allclose(out["points"], expected, rtol=0, atol=1e-12)
        assert out["conventions"]["vectors"] == vectors


def test_rotate_quarter_turn(client: TestClient) -> None:
    body = {"unit": "deg", "points": [[1, 0, 0], [0, 0, 1]],
            "rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90}}  # fmt: skip
    np.testing.assert_allclose(post_ok(client, "/v1/rotate", body)["points"],
                               [[0, 1, 0], [0, 0, 1]], atol=1e-15)  # fmt: skip


def test_rotate_across_handedness_mirrors_points(client: TestClient) -> None:
    body = {"handedness": "left", "output_handedness": "right", "points": [[1, 2, 3]],
            "rotation": {"type": "cardan", "angles": [0, 0, 0]}}  # fmt: skip
    assert post_ok(client, "/v1/rotate", body)["points"] == [[1, 2, -3]]
    rotated = post_ok(
        client, "/v1/rotate", {**body, "rotation": {"type": "cardan", "angles": [0.5, 0.2, -0.4]}}
    )
    same = post_ok(
        client,
        "/v1/rotate",
        {
            **body,
            "output_handedness": "left",
            "rotation": {"type": "cardan", "angles": [0.5, 0.2, -0.4]},
        },
    )
    np.testing.assert_allclose(rotated["points"], np.array(same["points"]) * [1, 1, -1], atol=1e-15)


def test_rotate_empty_and_limits(client: TestClient, small_client: TestClient) -> None:
    r = {"type": "cardan", "angles": [1, 2, 3]}
    assert post_ok(client, "/v1/rotate", {"rotation": r, "points": []})["points"] == []
    assert small_client.post(
        "/v1/rotate", json={"rotation": r, "points": [[0, 0, 0]] * 5}
    ).is_success
    body = problem(small_client.post("/v1/rotate", json={"rotation": r, "points": [[0, 0, 0]] * 6}),
                   413, "limit-exceeded")  # fmt: skip
    assert body["errors"][0]["loc"] == ["body", "points"]


def test_rotate_overflow_is_an_error_not_null(client: TestClient) -> None:
    body = {"unit": "deg", "points": [[1.7e308, 1.7e308, 0]],
            "rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 45}}  # fmt: skip
    problem(client.post("/v1/rotate", json=body), 422, "non-finite-result")


def test_compose_world_and_body(client: TestClient) -> None:
    rotations = [{"type": "axis_angle", "axis": [1, 0, 0], "angle": 0.1},
                 {"type": "axis_angle", "axis": [0, 1, 0], "angle": 0.2},
                 {"type": "axis_angle", "axis": [0, 0, 1], "angle": 0.3}]  # fmt: skip
    world = post_ok(client, "/v1/compose", {"rotations": rotations, "to": ["cardan", "matrix"]})
    np.testing.assert_allclose(world["rotation"]["cardan"]["angles"], [0.1, 0.2, 0.3], atol=1e-15)
    assert world["frame"] == "world"
    body = post_ok(
        client,
        "/v1/compose",
        {
            "rotations": rotations,
            "frame": "body",
            "to": ["euler"],
            "euler": {"sequence": "xyz", "frame": "intrinsic"},
        },
    )
    np.testing.assert_allclose(body["rotation"]["euler"]["angles"], [0.1, 0.2, 0.3], atol=1e-15)
    # row convention: first applied first in the product
    Rs = [np.array(post_ok(client, "/v1/convert", {"rotation": r, "to": ["matrix"]})["rotation"]
                   ["matrix"]) for r in rotations]  # fmt: skip
    np.testing.assert_allclose(world["rotation"]["matrix"], Rs[0] @ Rs[1] @ Rs[2], atol=1e-15)


def test_compose_matches_scipy_on_a_long_chain(client: TestClient) -> None:
    rvs = np.random.default_rng(5).normal(size=(257, 3))
    body = {"rotations": [{"type": "rotation_vector", "vector": list(v)} for v in rvs],
            "to": ["quaternion"]}  # fmt: skip
    q = quat(post_ok(client, "/v1/compose", body)["rotation"]["quaternion"])
    ref = Rotation.identity()
    for v in rvs:
        ref = Rotation.from_rotvec(v) * ref
    assert rotation_distance(q, ref.as_quat()[[3, 0, 1, 2]]) < 1e-12


def test_compose_limit(small_client: TestClient) -> None:
    r = {"type": "cardan", "angles": [0, 0, 0]}
    problem(small_client.post("/v1/compose", json={"rotations": [r] * 4}), 413, "limit-exceeded")


@pytest.mark.parametrize("frame", ["world", "body"])
def test_relative_rotation_and_angle(client: TestClient, frame: str) -> None:
    a, b = Rotation.from_rotvec([0.2, 0.5, -1.0]), Rotation.from_rotvec([-0.7, 0.1, 0.4])
    body = {"preset": "scipy", "frame": frame, "to": ["quaternion"],
            "start": {"type": "rotation_vector", "vector": list(a.as_rotvec())},
            "end": {"type": "rotation_vector", "vector": list(b.as_rotvec())}}  # fmt: skip
    out = post_ok(client, "/v1/relative", body)
    expected = b * a.inv() if frame == "world" else a.inv() * b
    assert (
        rotation_distance(quat(out["rotation"]["quaternion"]), expected.as_quat()[[3, 0, 1, 2]])
        < 1e-12
    )
    assert out["angle"] == pytest.approx(expected.magnitude(), abs=1e-12)
    assert out["frame"] == frame


def test_relative_in_degrees(client: TestClient) -> None:
    body = {"unit": "deg", "to": ["axis_angle"],
            "start": {"type": "cardan", "angles": [0, 0, 10]},
            "end": {"type": "cardan", "angles": [0, 0, 40]}}  # fmt: skip
    out = post_ok(client, "/v1/relative", body)
    assert out["angle"] == pytest.approx(30, abs=1e-12)
    np.testing.assert_allclose(out["rotation"]["axis_angle"]["axis"], [0, 0, 1], atol=1e-15)
