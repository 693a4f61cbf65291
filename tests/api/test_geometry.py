"""POST /v1/align, /v1/mean and /v1/random against scipy, their conventions, errors and limits,
and the uniformity of unseeded random rotations."""

from __future__ import annotations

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


def quats(rotations: list[dict[str, Any]]) -> np.ndarray:
    return np.array([[r["quaternion"][k] for k in "wxyz"] for r in rotations])


def as_rotation(q: np.ndarray) -> dict[str, Any]:
    return {"type": "quaternion", **dict(zip("wxyz", map(float, q), strict=True))}


def pairs(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    source = rng.normal(size=(n, 3)) * 5
    target = Rotation.random(rng=rng).apply(source) + 0.1 * rng.normal(size=(n, 3))
    return source, target, rng.uniform(0.2, 4, size=n)


@pytest.mark.parametrize("weighted", [False, True])
def test_align_matches_scipy(client: TestClient, weighted: bool) -> None:
    source, target, weights = pairs(30, 71)
    body: dict[str, Any] = {
        "preset": "scipy",
        "source": source.tolist(),
        "target": target.tolist(),
        "to": ["quaternion", "matrix"],
    }
    if weighted:
        body["weights"] = weights.tolist()
    out = post_ok(client, "/v1/align", body)
    R, rssd, sensitivity = Rotation.align_vectors(
        target, source, weights if weighted else None, return_sensitivity=True
    )
    assert rotation_distance(quats([out["rotation"]])[0], from_scipy(R)) < 1e-12
    assert out["rssd"] == pytest.approx(rssd, rel=1e-9)
    np.testing.assert_allclose(out["sensitivity"], sensitivity, rtol=1e-10)
    # column convention (scipy's preset): target ≈ R source
    np.testing.assert_allclose(
        np.array(out["rotation"]["matrix"]) @ source.T, R.apply(source).T, atol=1e-12
    )
    assert list(out) == ["rotation", "rssd", "sensitivity", "conventions"]


def test_align_in_row_convention_degrees_and_mirrored_output(client: TestClient) -> None:
    source, target, _ = pairs(6, 72)
    body = {
        "unit": "deg",
        "source": source.tolist(),
        "target": target.tolist(),
        "to": ["matrix", "quaternion"],
        "output_handedness": "right",
    }
    out = post_ok(client, "/v1/align", body)
    R, rssd, sensitivity = Rotation.align_vectors(target, source, return_sensitivity=True)
    # the same fit, mirrored: quaternion (w, -x, -y, z), row matrix with target' ≈ source' M
    expected = mirror_quaternion(from_scipy(R))
    assert rotation_distance(quats([out["rotation"]])[0], expected) < 1e-12
    M = np.array(out["rotation"]["matrix"])
    np.testing.assert_allclose(
        mirror_points(source) @ M, mirror_points(R.apply(source)), atol=1e-11
    )
    assert out["rssd"] == pytest.approx(rssd, rel=1e-9)  # lengths: no unit, no mirror
    S = np.diag([1.0, 1, -1])
    np.testing.assert_allclose(
        out["sensitivity"], S @ sensitivity @ S * np.rad2deg(1) ** 2, rtol=1e-10
    )


def test_align_one_pair(client: TestClient) -> None:
    out = post_ok(
        client,
        "/v1/align",
        {"source": [[1, 0, 0]], "target": [[-2, 0, 0]], "preset": "scipy", "to": ["quaternion"]},
    )
    R, rssd = Rotation.align_vectors([[-2, 0, 0]], [[1, 0, 0]])
    assert rotation_distance(quats([out["rotation"]])[0], from_scipy(R)) < 1e-15
    assert out["rssd"] == pytest.approx(rssd, abs=1e-15) == 1
    assert "sensitivity" not in out


@pytest.mark.parametrize(
    ("body", "status", "type_", "loc"),
    [
        (
            {"source": [[1, 0, 0], [2, 0, 0]], "target": [[0, 1, 0], [0, 2, 0]]},
            422,
            "not-unique",
            ["body", "source"],
        ),
        (
            {"source": [[1, 0, 0], [0, 1, 0]], "target": [[0, 1, 0]]},
            422,
            "length-mismatch",
            ["body", "target"],
        ),
        (
            {"source": [[1, 0, 0], [0, 1, 0]], "target": [[0, 1, 0], [1, 0, 0]], "weights": [1]},
            422,
            "length-mismatch",
            ["body", "weights"],
        ),
        (
            {"source": [[1, 0, 0], [0, 1, 0]], "target": [[0, 1, 0], [1, 0, 0]], "weights": [0, 0]},
            422,
            "invalid-weights",
            ["body", "weights"],
        ),
        (
            {
                "source": [[1, 0, 0], [0, 1, 0]],
                "target": [[0, 1, 0], [1, 0, 0]],
                "weights": [1, -1],
            },
            422,
            "validation-error",
            ["body", "weights", 1],
        ),
        (
            {"source": [[1, 0, 0], [0, 0, 0]], "target": [[0, 1, 0], [1, 0, 0]]},
            422,
            "zero-norm",
            ["body", "source", 1],
        ),
        ({"source": [], "target": []}, 422, "length-mismatch", ["body", "source"]),
        (
            {
                "source": [[1e-160, 0, 0], [0, 1e-160, 0]],
                "target": [[0, 1e-160, 0], [1e-160, 0, 0]],
            },
            422,
            "non-finite",
            ["body", "source"],
        ),
        ({"source": [[1, 0, 0]]}, 422, "validation-error", ["body", "target"]),
    ],
)
def test_align_errors(
    client: TestClient, body: dict[str, Any], status: int, type_: str, loc: list[Any]
) -> None:
    error = problem(client.post("/v1/align", json=body), status, type_)
    assert error["errors"][0]["loc"] == loc


def test_align_of_huge_vectors(client: TestClient) -> None:
    """Pairs of vectors near float64's top: the half turn that swaps x and y (was a 500)."""
    body = {"source": [[1e200, 0, 0], [0, 1e200, 0]], "target": [[0, 1e200, 0], [1e200, 0, 0]],
            "preset": "scipy"}  # fmt: skip
    out = post_ok(client, "/v1/align", body)
    got = np.array([out["rotation"]["quaternion"][k] for k in "wxyz"])
    assert rotation_distance(got, np.array([0, 0.5**0.5, 0.5**0.5, 0])) < 1e-15
    assert out["rssd"] < 1e-14 * 1e200
    assert np.all(np.array(out["sensitivity"]) == 0.0)  # ~1e-400: it underflows


def test_align_limit(small_client: TestClient) -> None:
    body = {"source": [[1, 0, 0]] * 6, "target": [[1, 0, 0]] * 6}  # max_points = 5
    error = problem(small_client.post("/v1/align", json=body), 413, "limit-exceeded")
    assert error["errors"][0]["loc"] == ["body", "source"]


def test_mean_matches_scipy(client: TestClient) -> None:
    q = random_quaternions(50, 73)
    weights = np.random.default_rng(74).uniform(0, 3, size=50)
    for w in (None, weights):
        body: dict[str, Any] = {"rotations": [as_rotation(p) for p in q], "to": ["quaternion"]}
        if w is not None:
            body["weights"] = w.tolist()
        out = post_ok(client, "/v1/mean", body)
        expected = from_scipy(to_scipy(q).mean(w))
        assert rotation_distance(quats([out["rotation"]])[0], expected) < 1e-12


def test_mean_of_yaws_and_mirror(client: TestClient) -> None:
    rotations = [{"type": "cardan", "angles": [0, 0, a]} for a in (10, 20, 60)]
    out = post_ok(
        client, "/v1/mean", {"unit": "deg", "rotations": rotations, "to": ["cardan", "quaternion"]}
    )
    expected = Rotation.from_euler("z", [[10], [20], [60]], degrees=True).mean()
    np.testing.assert_allclose(
        out["rotation"]["cardan"]["angles"],
        [0, 0, expected.as_euler("xyz", degrees=True)[2]],
        atol=1e-12,
    )
    mirrored = post_ok(
        client,
        "/v1/mean",
        {"unit": "deg", "rotations": rotations, "output_handedness": "right", "to": ["quaternion"]},
    )
    assert (
        rotation_distance(
            quats([mirrored["rotation"]])[0], mirror_quaternion(quats([out["rotation"]])[0])
        )
        < 1e-15
    )


@pytest.mark.parametrize(
    ("body", "type_", "loc"),
    [
        (
            {
                "rotations": [
                    {"type": "cardan", "angles": [0, 0, 0]},
                    {"type": "axis_angle", "axis": [1, 0, 0], "angle": 3.141592653589793},
                ]
            },
            "not-unique",
            ["body", "rotations"],
        ),
        (
            {"rotations": [{"type": "cardan", "angles": [0, 0, 0]}], "weights": [1, 2]},
            "length-mismatch",
            ["body", "weights"],
        ),
        (
            {"rotations": [{"type": "cardan", "angles": [0, 0, 0]}], "weights": [0]},
            "invalid-weights",
            ["body", "weights"],
        ),
        ({"rotations": []}, "validation-error", ["body", "rotations"]),
        (
            {"rotations": [{"type": "quaternion", "w": 0, "x": 0, "y": 0, "z": 0}]},
            "zero-norm",
            ["body", "rotations", 0],
        ),
    ],
)
def test_mean_errors(client: TestClient, body: dict[str, Any], type_: str, loc: list[Any]) -> None:
    error = problem(client.post("/v1/mean", json=body), 422, type_)
    assert error["errors"][0]["loc"] == loc


@pytest.mark.parametrize("seed", [0, 42, 2**53 - 1])
def test_random_with_a_seed_is_scipys(client: TestClient, seed: int) -> None:
    out = post_ok(
        client, "/v1/random", {"count": 100, "seed": seed, "preset": "scipy", "to": ["quaternion"]}
    )
    expected = from_scipy(Rotation.random(100, rng=np.random.default_rng(seed)))
    assert rotation_distance(quats(out["rotations"]), expected).max() < 1e-15
    assert out["seed"] == seed
    # drawn in the input coordinates: the same numbers, mirrored on the way out
    mirrored = post_ok(
        client,
        "/v1/random",
        {"count": 100, "seed": seed, "output_handedness": "right", "to": ["quaternion"]},
    )
    assert (
        rotation_distance(quats(mirrored["rotations"]), mirror_quaternion(expected)).max() < 1e-15
    )


def test_random_without_a_seed_answers_the_seed_it_drew(client: TestClient) -> None:
    a = post_ok(client, "/v1/random", {"count": 5, "to": ["quaternion"]})
    b = post_ok(client, "/v1/random", {"count": 5, "to": ["quaternion"]})
    assert a["seed"] != b["seed"] and 0 <= a["seed"] < 2**53
    again = post_ok(client, "/v1/random", {"count": 5, "seed": a["seed"], "to": ["quaternion"]})
    assert again["rotations"] == a["rotations"]


def test_unseeded_random_rotations_are_uniform(client: TestClient) -> None:
    """10,000 unseeded rotations: the rotation angle θ follows the Haar CDF (θ − sin θ)/π and
    the axis is uniform on the sphere (its z component uniform in [-1, 1]). Kolmogorov–Smirnov
    at √n·D < 3.5: a uniform sampler fails this with probability ~5e-11 per statistic, while
    a sampler uniform in the angle instead (D = 1/π) or in Euler angles fails it by far."""
    n = 10_000
    out = post_ok(client, "/v1/random", {"count": n, "to": ["axis_angle"]})
    theta = np.sort([r["axis_angle"]["angle"] for r in out["rotations"]])
    axis_z = np.sort([r["axis_angle"]["axis"][2] for r in out["rotations"]])
    empirical_hi, empirical_lo = np.arange(1, n + 1) / n, np.arange(n) / n

    def ks(values: np.ndarray, cdf: np.ndarray) -> float:
        return float(max((empirical_hi - cdf).max(), (cdf - empirical_lo).max()))

    assert np.sqrt(n) * ks(theta, (theta - np.sin(theta)) / np.pi) < 3.5
    assert np.sqrt(n) * ks(axis_z, (axis_z + 1) / 2) < 3.5
    # the statistic can fail: the same test rejects angles drawn uniformly in [0, π]
    uniform_angle = np.sort(np.random.default_rng(75).uniform(0, np.pi, n))
    assert np.sqrt(n) * ks(uniform_angle, (uniform_angle - np.sin(uniform_angle)) / np.pi) > 3.5


@pytest.mark.parametrize(
    ("body", "status", "type_", "loc"),
    [
        ({"count": 0}, 422, "validation-error", ["body", "count"]),
        ({"count": 2.5}, 422, "validation-error", ["body", "count"]),
        ({"count": 2, "seed": -1}, 422, "validation-error", ["body", "seed"]),
        ({"count": 2, "seed": 2**53}, 422, "validation-error", ["body", "seed"]),
        ({}, 422, "validation-error", ["body", "count"]),
    ],
)
def test_random_errors(
    client: TestClient, body: dict[str, Any], status: int, type_: str, loc: list[Any]
) -> None:
    error = problem(client.post("/v1/random", json=body), status, type_)
    assert error["errors"][0]["loc"] == loc


def test_random_limit(small_client: TestClient) -> None:
    assert len(post_ok(small_client, "/v1/random", {"count": 3})["rotations"]) == 3
    error = problem(small_client.post("/v1/random", json={"count": 10**12}), 413, "limit-exceeded")
    assert error["errors"][0]["loc"] == ["body", "count"]
