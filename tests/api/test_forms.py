"""MRP and Davenport angles in and out through the API: scipy's numbers, their conventions
(dimensionless MRP mirrored as axial vectors, Davenport axes re-expressed as directions) and
their errors."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation

from ..helpers import (
    angle_difference,
    from_scipy,
    mirror_axial,
    mirror_points,
    mirror_quaternion,
    post_ok,
    problem,
    random_quaternions,
    rotation_distance,
    to_scipy,
)

Q = random_quaternions(20, 61)
ZXZ: list[list[float]] = [[0, 0, 1], [1, 0, 0], [0, 0, 1]]
# 0 ⊥ 1 and 1 ⊥ 2, with 0 and 2 at an angle
TILTED: list[list[float]] = [[1, 2, 0], [-2, 1, 0], [1, 2, 1.5]]


def quats(rotations: list[dict[str, Any]]) -> np.ndarray:
    return np.array([[r["quaternion"][k] for k in "wxyz"] for r in rotations])


def as_rotation(q: np.ndarray) -> dict[str, Any]:
    return {"type": "quaternion", **dict(zip("wxyz", map(float, q), strict=True))}


@pytest.mark.parametrize("unit", ["rad", "deg"])
def test_mrp_in_and_out_match_scipy_and_ignore_the_unit(client: TestClient, unit: str) -> None:
    p = to_scipy(Q).as_mrp() * 3  # lengths beyond 1 too: the shadow set
    out = post_ok(
        client,
        "/v1/convert",
        {
            "preset": "scipy",
            "unit": unit,
            "to": ["quaternion", "mrp"],
            "rotations": [{"type": "mrp", "vector": v.tolist()} for v in p],
        },
    )
    expected = Rotation.from_mrp(p)
    assert rotation_distance(quats(out["rotations"]), from_scipy(expected)).max() < 1e-15
    np.testing.assert_allclose([r["mrp"] for r in out["rotations"]], expected.as_mrp(), atol=1e-15)
    one = post_ok(
        client,
        "/v1/convert",
        {"unit": unit, "to": ["mrp"], "rotation": {"type": "mrp", "vector": p[0].tolist()}},
    )
    np.testing.assert_allclose(one["rotation"]["mrp"], expected[0].as_mrp(), atol=1e-15)


def test_mrp_is_mirrored_as_an_axial_vector(client: TestClient) -> None:
    p = [0.1, -0.3, 0.2]
    out = post_ok(
        client,
        "/v1/convert",
        {
            "rotation": {"type": "mrp", "vector": p},
            "output_handedness": "right",
            "to": ["mrp", "quaternion"],
        },
    )
    np.testing.assert_allclose(out["rotation"]["mrp"], mirror_axial(np.array(p)), atol=1e-16)
    left = from_scipy(Rotation.from_mrp(p))
    assert rotation_distance(quats([out["rotation"]])[0], mirror_quaternion(left)) < 1e-16


@pytest.mark.parametrize("frame", ["extrinsic", "intrinsic"])
@pytest.mark.parametrize("axes", [ZXZ, TILTED])
def test_davenport_in_and_out_match_scipy(client: TestClient, frame: str, axes: Any) -> None:
    a = np.array(axes, dtype=float)
    angles = np.random.default_rng(62).uniform(-3, 3, size=(20, 3))
    body = {
        "preset": "scipy",
        "to": ["quaternion", "davenport"],
        "davenport": {"axes": axes, "frame": frame},
        "rotations": [
            {"type": "davenport", "axes": axes, "frame": frame, "angles": v.tolist()}
            for v in angles
        ],
    }
    out = post_ok(client, "/v1/convert", body)["rotations"]
    expected = Rotation.from_davenport(a, frame, angles)
    assert rotation_distance(quats(out), from_scipy(expected)).max() < 1e-14
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        expected_angles = expected.as_davenport(a, frame)
    got = np.array([r["davenport"]["angles"] for r in out])
    assert angle_difference(got, expected_angles).max() < 1e-12
    unit_axes = a / np.linalg.norm(a, axis=1, keepdims=True)
    assert out[0]["davenport"]["frame"] == frame
    np.testing.assert_allclose(out[0]["davenport"]["axes"], unit_axes, atol=1e-16)
    assert all(r["davenport"]["gimbal_lock"] is False for r in out)


def test_davenport_is_given_only_with_its_axes(client: TestClient) -> None:
    rotation = {"type": "cardan", "angles": [0.1, 0.2, 0.3]}
    plain = post_ok(client, "/v1/convert", {"rotation": rotation})["rotation"]
    assert "davenport" not in plain and "mrp" in plain
    spec = {"axes": ZXZ, "frame": "extrinsic"}
    full = post_ok(client, "/v1/convert", {"rotation": rotation, "davenport": spec})["rotation"]
    assert "davenport" in full  # part of the default `to` once its axes are given
    error = problem(
        client.post("/v1/convert", json={"rotation": rotation, "to": ["davenport"]}),
        422,
        "validation-error",
    )
    assert error["errors"][0]["loc"] == ["body", "davenport"]
    # every operation that answers rotations takes it
    keys = [{"time": 0, "rotation": rotation}, {"time": 1, "rotation": rotation}]
    frames = post_ok(
        client,
        "/v1/keyframes",
        {"keys": keys, "times": [0.5], "to": ["davenport"], "davenport": spec},
    )["frames"]
    assert frames[0]["rotation"]["davenport"]["angles"] == full["davenport"]["angles"]


def test_davenport_output_axes_follow_the_output_coordinates(client: TestClient) -> None:
    """The axes are directions given in the input coordinates: in mirrored output coordinates
    they are re-expressed as directions (z -> -z), and the angles about them change sign, as
    every angle does under a mirror; the Davenport angles still reproduce the output rotation."""
    q = Q[3]
    body = {
        "rotation": as_rotation(q),
        "to": ["davenport", "quaternion"],
        "davenport": {"axes": TILTED, "frame": "intrinsic"},
    }
    left = post_ok(client, "/v1/convert", body)["rotation"]
    right = post_ok(client, "/v1/convert", {**body, "output_handedness": "right"})["rotation"]
    unit_axes = np.array(TILTED) / np.linalg.norm(TILTED, axis=1, keepdims=True)
    np.testing.assert_allclose(right["davenport"]["axes"], mirror_points(unit_axes), atol=1e-16)
    np.testing.assert_allclose(
        right["davenport"]["angles"], -np.array(left["davenport"]["angles"]), atol=1e-12
    )
    out_axes = np.array(right["davenport"]["axes"])
    rebuilt = Rotation.from_davenport(out_axes, "intrinsic", right["davenport"]["angles"])
    assert rotation_distance(from_scipy(rebuilt), quats([right])[0]) < 1e-14
    # and an input given with the mirrored axes and angles is the same rotation
    again = post_ok(
        client,
        "/v1/convert",
        {
            "handedness": "right",
            "to": ["quaternion"],
            "rotation": {
                "type": "davenport",
                "axes": out_axes.tolist(),
                "frame": "intrinsic",
                "angles": right["davenport"]["angles"],
            },
        },
    )
    assert rotation_distance(quats([again["rotation"]])[0], quats([right])[0]) < 1e-14


def test_davenport_angles_are_in_the_request_unit(client: TestClient) -> None:
    out = post_ok(
        client,
        "/v1/convert",
        {
            "unit": "deg",
            "to": ["davenport", "cardan"],
            "davenport": {"axes": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "frame": "extrinsic"},
            "rotation": {
                "type": "davenport",
                "axes": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                "frame": "extrinsic",
                "angles": [10, 20, 30],
            },
        },
    )["rotation"]
    np.testing.assert_allclose(out["davenport"]["angles"], [10, 20, 30], atol=1e-12)
    np.testing.assert_allclose(out["cardan"]["angles"], [10, 20, 30], atol=1e-12)  # x-y-z fixed


@pytest.mark.parametrize(
    ("body", "type_", "loc"),
    [
        (
            {
                "rotation": {
                    "type": "davenport",
                    "axes": [[1, 0, 0], [1, 1, 0], [0, 0, 1]],
                    "frame": "extrinsic",
                    "angles": [0, 0, 0],
                }
            },
            "invalid-davenport-axes",
            ["body", "rotation", "axes"],
        ),
        (
            {
                "rotations": [
                    {"type": "cardan", "angles": [0, 0, 0]},
                    {
                        "type": "davenport",
                        "axes": [[0, 0, 0], [1, 0, 0], [0, 0, 1]],
                        "frame": "intrinsic",
                        "angles": [0, 0, 0],
                    },
                ]
            },
            "zero-norm",
            ["body", "rotations", 1, "axes"],
        ),
        (
            {
                "rotation": {"type": "cardan", "angles": [0, 0, 0]},
                "davenport": {"axes": [[1, 0, 0], [0, 1, 0], [0, 1, 1e-6]], "frame": "extrinsic"},
            },
            "invalid-davenport-axes",
            ["body", "davenport", "axes"],
        ),
        (
            {
                "rotation": {"type": "cardan", "angles": [0, 0, 0]},
                "davenport": {"axes": [[1, 0, 0], [0, 0, 0], [0, 0, 1]], "frame": "extrinsic"},
            },
            "zero-norm",
            ["body", "davenport", "axes", 1],
        ),
        (
            {
                "rotation": {
                    "type": "davenport",
                    "axes": [[1, 0, 0], [0, 1, 0]],
                    "frame": "extrinsic",
                    "angles": [0, 0, 0],
                }
            },
            "validation-error",
            ["body", "rotation", "axes", 2],
        ),
        (
            {"rotation": {"type": "mrp", "vector": [0, 0, "1"]}},
            "validation-error",
            ["body", "rotation", "vector", 2],
        ),
    ],
)
def test_form_errors(client: TestClient, body: dict[str, Any], type_: str, loc: list[Any]) -> None:
    error = problem(client.post("/v1/convert", json=body), 422, type_)
    assert error["errors"][0]["loc"] == loc


def test_davenport_at_gimbal_lock(client: TestClient) -> None:
    out = post_ok(
        client,
        "/v1/convert",
        {
            "unit": "deg",
            "to": ["davenport"],
            "davenport": {"axes": ZXZ, "frame": "extrinsic"},
            "rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 40},
        },
    )
    d = out["rotation"]["davenport"]
    assert d["gimbal_lock"] is True
    np.testing.assert_allclose(d["angles"], [40, 0, 0], atol=1e-12)
