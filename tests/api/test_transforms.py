"""POST /v1/transform and /v1/transform/{decompose,apply,compose,inverse}."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation

from ..helpers import post_ok as post
from ..helpers import problem, rotation_distance

Z90 = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90}
SRT = {"type": "srt", "scale": [2, 3, 4], "rotation": Z90, "translation": [10, 20, 30]}
IDENTITY = {"type": "cardan", "angles": [0, 0, 0]}


def parts(srt: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in srt.items() if k != "type"}


def test_transform_is_scale_rotate_translate_with_translation_in_the_last_row(
    client: TestClient,
) -> None:
    row = np.array(post(client, "/v1/transform", {"unit": "deg", **parts(SRT)})["matrix"])
    expected = np.array([[0, 2, 0, 0], [-3, 0, 0, 0], [0, 0, 4, 0], [10, 20, 30, 1]])
    np.testing.assert_allclose(row, expected, atol=1e-15)
    column = post(client, "/v1/transform", {"unit": "deg", "vectors": "column", **parts(SRT)})
    np.testing.assert_array_equal(np.array(column["matrix"]), row.T)
    assert column["conventions"]["vectors"] == "column"
    # scale and translation default to (1, 1, 1) and (0, 0, 0)
    only = post(client, "/v1/transform", {"unit": "deg", "rotation": Z90})["matrix"]
    np.testing.assert_allclose(only, [[0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
                               atol=1e-15)  # fmt: skip


def test_scipy_preset_matches_scipy(client: TestClient) -> None:
    r = Rotation.from_rotvec([0.3, -0.5, 1.2])
    body = {"preset": "scipy", "scale": [1, 2, 3], "translation": [4, 5, 6],
            "rotation": {"type": "rotation_vector", "vector": list(r.as_rotvec())}}  # fmt: skip
    M = np.array(post(client, "/v1/transform", body)["matrix"])
    np.testing.assert_allclose(M[:3, :3], r.as_matrix() @ np.diag([1, 2, 3]), atol=1e-15)
    np.testing.assert_array_equal(M[:3, 3], [4, 5, 6])


@pytest.mark.parametrize("vectors", ["row", "column"])
def test_decompose_round_trip(client: TestClient, vectors: str) -> None:
    rng = np.random.default_rng(7)
    for _ in range(5):
        rv = rng.normal(size=3)
        s, t = rng.uniform(0.1, 10, size=3), rng.normal(size=3) * 100
        body = {"vectors": vectors, "scale": list(s), "translation": list(t),
                "rotation": {"type": "rotation_vector", "vector": list(rv)}}  # fmt: skip
        M = post(client, "/v1/transform", body)["matrix"]
        out = post(client, "/v1/transform/decompose", {"vectors": vectors, "matrix": M,
                                                       "to": ["rotation_vector"]})  # fmt: skip
        np.testing.assert_allclose(out["scale"], s, rtol=1e-13)
        np.testing.assert_allclose(out["translation"], t, rtol=1e-13)
        back = Rotation.from_rotvec(out["rotation"]["rotation_vector"])
        assert back.approx_equal(Rotation.from_rotvec(rv), atol=1e-12)
        assert out["reflection"] is False
        assert set(out["rotation"]) == {"rotation_vector"}


def test_decompose_reflection_policy(client: TestClient) -> None:
    M = post(client, "/v1/transform", {"unit": "deg", **parts({**SRT, "scale": [2, -3, 4]})})
    body = {"unit": "deg", "matrix": M["matrix"], "to": ["quaternion"]}
    error = problem(client.post("/v1/transform/decompose", json=body), 422, "reflection")
    assert error["errors"][0]["loc"] == ["body", "matrix"]
    assert "negate_x" in error["detail"]
    out = post(client, "/v1/transform/decompose", {**body, "reflection": "negate_y"})
    np.testing.assert_allclose(out["scale"], [2, -3, 4], rtol=1e-15)
    assert out["reflection"] is True
    q = out["rotation"]["quaternion"]
    z90 = np.array([np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
    assert rotation_distance(np.array([q[k] for k in "wxyz"]), z90) < 1e-15


@pytest.mark.parametrize(
    ("matrix", "type_"),
    [
        ([[1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "not-affine"),
        ([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 0]], "not-affine"),
        ([[1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "singular-matrix"),
        ([[1, 0, 0, 0], [0.5, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "shear"),
    ],
)
def test_bad_matrices_are_located(client: TestClient, matrix: list[Any], type_: str) -> None:
    r = client.post("/v1/transform/decompose", json={"matrix": matrix})
    assert problem(r, 422, type_)["errors"][0]["loc"] == ["body", "matrix"]
    r = client.post("/v1/transform/inverse", json={"transform": {"type": "matrix",
                                                                 "matrix": matrix}})  # fmt: skip
    if type_ != "shear":  # a sheared matrix has an inverse
        assert problem(r, 422, type_)["errors"][0]["loc"] == ["body", "transform", "matrix"]
    if type_ == "not-affine":
        bad = {"type": "matrix", "matrix": matrix}
        r = client.post("/v1/transform/apply", json={"transform": bad, "points": [[1, 2, 3]]})
        assert problem(r, 422, type_)["errors"][0]["loc"] == ["body", "transform", "matrix"]
        r = client.post("/v1/transform/compose", json={"transforms": [SRT, bad]})
        assert problem(r, 422, type_)["errors"][0]["loc"] == ["body", "transforms", 1, "matrix"]


def test_schema_errors_are_located(client: TestClient) -> None:
    r = client.post("/v1/transform/decompose", json={"matrix": [[1, 0, 0, 0]] * 3})
    assert problem(r, 422, "validation-error")["errors"][0]["loc"] == ["body", "matrix", 3]
    r = client.post("/v1/transform", json={"rotation": IDENTITY, "scale": [1, 1]})
    assert problem(r, 422, "validation-error")["errors"][0]["loc"] == ["body", "scale", 2]
    r = client.post("/v1/transform/apply", json={"transform": {"type": "affine"}, "points": []})
    assert problem(r, 422, "validation-error")["errors"][0]["loc"] == ["body", "transform"]
    r = client.post("/v1/transform/compose", json={"transforms": []})
    assert problem(r, 422, "validation-error")["errors"][0]["loc"] == ["body", "transforms"]
    zero_axis = {**SRT, "rotation": {"type": "axis_angle", "axis": [0, 0, 0], "angle": 1}}
    r = client.post("/v1/transform/compose", json={"transforms": [SRT, SRT, zero_axis]})
    assert problem(r, 422, "zero-norm")["errors"][0]["loc"] == ["body", "transforms", 2,
                                                                "rotation", "axis"]  # fmt: skip
    r = client.post("/v1/transform/inverse", json={"transform": {**SRT, "scale": [1, 0, 1]}})
    assert problem(r, 422, "singular-matrix")["errors"][0]["loc"] == ["body", "transform", "scale"]


@pytest.mark.parametrize("vectors", ["row", "column"])
def test_apply_parts_and_matrix_agree(client: TestClient, vectors: str) -> None:
    points = np.random.default_rng(8).normal(size=(50, 3))
    by_parts = post(
        client,
        "/v1/transform/apply",
        {"vectors": vectors, "unit": "deg", "transform": SRT, "points": points.tolist()},
    )
    M = post(client, "/v1/transform", {"vectors": vectors, "unit": "deg", **parts(SRT)})["matrix"]
    by_matrix = post(client, "/v1/transform/apply", {"vectors": vectors, "points": points.tolist(),
                     "transform": {"type": "matrix", "matrix": M}})  # fmt: skip
    rotated = Rotation.from_rotvec([0, 0, np.pi / 2]).apply(points * [2, 3, 4]) + np.array(
        [10, 20, 30]
    )
    np.testing.assert_allclose(by_parts["points"], rotated, atol=1e-13)
    np.testing.assert_allclose(by_matrix["points"], rotated, atol=1e-13)


def test_apply_across_handedness_mirrors_points_and_translation(client: TestClient) -> None:
    points = [[1, 2, 3], [-4, 5, 0.5]]
    left = post(client, "/v1/transform/apply", {"unit": "deg", "transform": SRT, "points": points})
    right = post(client, "/v1/transform/apply", {"unit": "deg", "output_handedness": "right",
                                                 "transform": SRT, "points": points})  # fmt: skip
    np.testing.assert_allclose(right["points"], np.array(left["points"]) * [1, 1, -1], atol=1e-14)
    for vectors in ("row", "column"):
        M = post(client, "/v1/transform", {"unit": "deg", "vectors": vectors, **parts(SRT)})
        as_matrix = {"type": "matrix", "matrix": M["matrix"]}
        out = post(client, "/v1/transform/apply", {"vectors": vectors, "output_handedness":
                   "right", "transform": as_matrix, "points": points})  # fmt: skip
        np.testing.assert_allclose(out["points"], right["points"], atol=1e-14)
        M_right = post(client, "/v1/transform/compose", {"vectors": vectors, "output_handedness":
                       "right", "transforms": [as_matrix]})["matrix"]  # fmt: skip
        M_direct = post(client, "/v1/transform", {"unit": "deg", "vectors": vectors,
                        "output_handedness": "right", **parts(SRT)})["matrix"]  # fmt: skip
        np.testing.assert_allclose(M_right, M_direct, atol=1e-14)


def test_apply_limits_and_empty(client: TestClient, small_client: TestClient) -> None:
    assert post(client, "/v1/transform/apply", {"transform": SRT, "points": []})["points"] == []
    body = {"transform": SRT, "points": [[0, 0, 0]] * 6}
    error = problem(small_client.post("/v1/transform/apply", json=body), 413, "limit-exceeded")
    assert error["errors"][0]["loc"] == ["body", "points"]
    error = problem(small_client.post("/v1/transform/compose", json={"transforms": [SRT] * 4}),
                    413, "limit-exceeded")  # fmt: skip
    assert error["errors"][0]["loc"] == ["body", "transforms"]


def test_apply_overflow_is_an_error_not_null(client: TestClient) -> None:
    body = {"transform": {**SRT, "scale": [1e300, 1, 1]}, "points": [[1e300, 0, 0]]}
    problem(client.post("/v1/transform/apply", json=body), 422, "non-finite-result")


@pytest.mark.parametrize("vectors", ["row", "column"])
def test_compose_order_and_inverse(client: TestClient, vectors: str) -> None:
    second = {"type": "srt", "rotation": {"type": "axis_angle", "axis": [1, 0, 0], "angle": 30},
              "scale": [1, 1, 0.5], "translation": [0, -1, 2]}  # fmt: skip
    base = {"vectors": vectors, "unit": "deg"}
    chained = post(client, "/v1/transform/compose", {**base, "transforms": [SRT, second]})
    points = [[1, 2, 3], [0, 0, 0]]
    step = post(client, "/v1/transform/apply", {**base, "transform": SRT, "points": points})
    step = post(client, "/v1/transform/apply", {**base, "transform": second,
                                                "points": step["points"]})  # fmt: skip
    once = post(client, "/v1/transform/apply", {**base, "points": points,
                "transform": {"type": "matrix", "matrix": chained["matrix"]}})  # fmt: skip
    np.testing.assert_allclose(once["points"], step["points"], atol=1e-13)
    M1 = np.array(post(client, "/v1/transform", {**base, **parts(SRT)})["matrix"])
    M2 = np.array(post(client, "/v1/transform", {**base, **parts(second)})["matrix"])
    np.testing.assert_allclose(chained["matrix"], M1 @ M2 if vectors == "row" else M2 @ M1,
                               atol=1e-13)  # fmt: skip
    r = client.post("/v1/transform/inverse", json={**base, "transform": SRT})
    assert "-0.0" not in r.text
    inverse = r.json()["matrix"]
    np.testing.assert_allclose(np.array(inverse) @ M1, np.eye(4), atol=1e-14)
