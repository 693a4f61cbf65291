"""POST /v1/convert: single and batch, every form, conventions, presets, against scipy."""

from __future__ import annotations

import warnings
import zlib
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation

from service.core.euler import SEQUENCES

from ..helpers import angle_difference, problem, random_quaternions, rotation_distance

FRAMES = ("extrinsic", "intrinsic")


def quat(d: dict[str, float]) -> np.ndarray:
    return np.array([d["w"], d["x"], d["y"], d["z"]])


def convert(client: TestClient, body: dict[str, Any]) -> dict[str, Any]:
    r = client.post("/v1/convert", json=body)
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "application/json"
    out: dict[str, Any] = r.json()
    return out


def test_single_cardan_to_every_form(client: TestClient) -> None:
    out = convert(client, {"rotation": {"type": "cardan", "angles": [0.1, 0.2, 0.3]}})
    rot = out["rotation"]
    assert set(rot) == {"quaternion", "matrix", "cardan", "euler", "axis_angle", "rotation_vector",
                        "mrp"}  # fmt: skip  # and "davenport" only with its axes
    ref = Rotation.from_euler("xyz", [0.1, 0.2, 0.3])
    np.testing.assert_allclose(rot["mrp"], ref.as_mrp(), atol=1e-15)
    np.testing.assert_allclose(np.array(rot["matrix"]), ref.as_matrix().T, atol=1e-15)  # row
    assert rotation_distance(quat(rot["quaternion"]), ref.as_quat()[[3, 0, 1, 2]]) < 1e-15
    np.testing.assert_allclose(rot["cardan"]["angles"], [0.1, 0.2, 0.3], atol=1e-15)
    assert rot["cardan"]["gimbal_lock"] is False
    assert rot["euler"]["sequence"] == "xyz" and rot["euler"]["frame"] == "extrinsic"
    np.testing.assert_allclose(rot["rotation_vector"], ref.as_rotvec(), atol=1e-15)
    aa = rot["axis_angle"]
    np.testing.assert_allclose(np.array(aa["axis"]) * aa["angle"], ref.as_rotvec(), atol=1e-15)
    assert rot["quaternion"]["w"] >= 0
    assert out["conventions"] == {
        "preset": "dxlib", "vectors": "row", "handedness": "left", "output_handedness": "left",
        "unit": "rad", "euler": {"sequence": "xyz", "frame": "extrinsic"},
        "output_preset": "dxlib", "axes": "RUF", "output_axes": "RUF", "output_vectors": "row",
        "output_unit": "rad", "input_euler": {"sequence": "xyz", "frame": "extrinsic"},
    }  # fmt: skip


@pytest.mark.parametrize("unit", ["rad", "deg"])
@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("sequence", SEQUENCES)
def test_batch_euler_in_and_out_matches_scipy(
    client: TestClient, sequence: str, frame: str, unit: str
) -> None:
    rng = np.random.default_rng(zlib.crc32(f"{sequence}{frame}{unit}".encode()))
    ref = Rotation.from_quat(
        random_quaternions(1000, seed=int(rng.integers(1 << 30)))[:, [1, 2, 3, 0]]
    )
    seq = sequence if frame == "extrinsic" else sequence.upper()
    degrees = unit == "deg"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        angles = ref.as_euler(seq, degrees=degrees)
    body = {
        "preset": "scipy",
        "unit": unit,
        "euler": {"sequence": sequence, "frame": frame},
        "to": ["quaternion", "matrix", "euler", "rotation_vector"],
        "rotations": [
            {"type": "euler", "sequence": sequence, "frame": frame, "angles": list(a)}
            for a in angles
        ],
    }
    out = convert(client, body)["rotations"]
    q = np.array([quat(o["quaternion"]) for o in out])
    assert rotation_distance(q, ref.as_quat()[:, [3, 0, 1, 2]]).max() < 1e-12
    np.testing.assert_allclose(np.array([o["matrix"] for o in out]), ref.as_matrix(), atol=1e-12)
    scale = np.pi / 180 if degrees else 1.0
    got = np.array([o["euler"]["angles"] for o in out]) * scale
    assert angle_difference(got, angles * scale).max() < 1e-12
    rv = np.array([o["rotation_vector"] for o in out]) * scale
    np.testing.assert_allclose(rv, ref.as_rotvec(), atol=1e-12)


def test_batch_mixes_types_and_keeps_order(client: TestClient) -> None:
    s = np.sqrt(0.5)
    rotations = [
        {"type": "quaternion", "w": s, "x": 0, "y": 0, "z": s},
        {"type": "axis_angle", "axis": [0, 0, 2], "angle": 90},
        {"type": "rotation_vector", "vector": [0, 0, 90]},
        {"type": "cardan", "angles": [0, 0, 90]},
        {"type": "euler", "sequence": "zyz", "frame": "intrinsic", "angles": [45, 0, 45]},
        {"type": "matrix", "matrix": [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]},  # row: x -> y
        {"type": "euler", "sequence": "zxy", "frame": "extrinsic", "angles": [90, 0, 0]},
    ]
    out = convert(client, {"unit": "deg", "to": ["quaternion"], "rotations": rotations})
    for o in out["rotations"]:
        assert set(o) == {"quaternion"}
        np.testing.assert_allclose(quat(o["quaternion"]), [s, 0, 0, s], atol=1e-15)


def test_output_forms_are_selectable(client: TestClient) -> None:
    out = convert(client, {"rotation": {"type": "cardan", "angles": [0, 0, 0]}, "to": ["matrix"]})
    assert set(out["rotation"]) == {"matrix"}


@pytest.mark.parametrize(
    ("preset", "axes", "vectors", "handedness", "sequence"),
    [
        ("dxlib", "RUF", "row", "left", "xyz"),
        ("directx", "RUF", "row", "left", "zxy"),
        ("opengl", "RUB", "column", "right", "xyz"),
        ("scipy", "RUB", "column", "right", "xyz"),
        ("ros", "FLU", "column", "right", "xyz"),  # REP 103; RUB before the axes existed
    ],
)
def test_presets_resolve_and_are_echoed(
    client: TestClient, preset: str, axes: str, vectors: str, handedness: str, sequence: str
) -> None:
    conv = convert(client, {"preset": preset, "rotation": {"type": "cardan", "angles": [0, 0, 0]}})[
        "conventions"
    ]
    euler = {"sequence": sequence, "frame": "extrinsic"}
    assert conv == {
        "preset": preset, "vectors": vectors, "handedness": handedness,
        "output_handedness": handedness, "unit": "rad", "euler": euler,
        "output_preset": preset, "axes": axes, "output_axes": axes, "output_vectors": vectors,
        "output_unit": "rad", "input_euler": euler,
    }  # fmt: skip


def test_explicit_fields_override_the_preset(client: TestClient) -> None:
    body = {
        "preset": "opengl",
        "vectors": "row",
        "output_handedness": "left",
        "euler": {"sequence": "zyx", "frame": "intrinsic"},
        "rotation": {"type": "cardan", "angles": [0, 0, 0]},
    }
    conv = convert(client, body)["conventions"]
    assert conv["vectors"] == "row"
    assert conv["handedness"] == "right"  # from the preset
    assert conv["output_handedness"] == "left"
    assert conv["euler"] == {"sequence": "zyx", "frame": "intrinsic"}


def test_directx_roll_pitch_yaw(client: TestClient) -> None:
    # XMMatrixRotationRollPitchYaw(pitch, yaw, roll): roll about Z, then pitch about X, then yaw
    # about Y, fixed axes, row vectors: M = Rz(roll) Rx(pitch) Ry(yaw) with the document's
    # left-handed row matrices.
    pitch, yaw, roll = 0.3, -0.8, 1.1
    body = {
        "preset": "directx",
        "rotation": {"type": "euler", "sequence": "zxy", "frame": "extrinsic",
                     "angles": [roll, pitch, yaw]},
        "to": ["matrix", "euler"],
    }  # fmt: skip
    rot = convert(client, body)["rotation"]
    c, s = np.cos, np.sin
    Rx = np.array([[1, 0, 0], [0, c(pitch), s(pitch)], [0, -s(pitch), c(pitch)]])
    Ry = np.array([[c(yaw), 0, -s(yaw)], [0, 1, 0], [s(yaw), 0, c(yaw)]])
    Rz = np.array([[c(roll), s(roll), 0], [-s(roll), c(roll), 0], [0, 0, 1]])
    np.testing.assert_allclose(rot["matrix"], Rz @ Rx @ Ry, atol=1e-15)
    np.testing.assert_allclose(rot["euler"]["angles"], [roll, pitch, yaw], atol=1e-15)


def test_row_and_column_matrices_are_transposes(client: TestClient) -> None:
    r = {"type": "cardan", "angles": [0.4, -0.2, 1.3]}
    row = convert(client, {"vectors": "row", "rotation": r, "to": ["matrix"]})
    col = convert(client, {"vectors": "column", "rotation": r, "to": ["matrix"]})
    np.testing.assert_array_equal(np.array(row["rotation"]["matrix"]).T, col["rotation"]["matrix"])
    # and a matrix input is read in the request's convention
    M = np.array(row["rotation"]["matrix"])
    back = convert(client, {"vectors": "column", "to": ["cardan"],
                            "rotation": {"type": "matrix", "matrix": M.T.tolist()}})  # fmt: skip
    np.testing.assert_allclose(back["rotation"]["cardan"]["angles"], [0.4, -0.2, 1.3], atol=1e-15)


def test_handedness_conversion_mirrors_z(client: TestClient) -> None:
    body = {
        "handedness": "left",
        "output_handedness": "right",
        "rotation": {"type": "quaternion", "w": 0.5, "x": 0.5, "y": -0.5, "z": 0.5},
        "to": ["quaternion", "axis_angle", "cardan"],
    }
    rot = convert(client, body)["rotation"]
    np.testing.assert_allclose(quat(rot["quaternion"]), [0.5, -0.5, 0.5, 0.5], atol=1e-15)
    left = convert(client, {**body, "output_handedness": "left"})["rotation"]
    ax_l, ax_r = np.array(left["axis_angle"]["axis"]), np.array(rot["axis_angle"]["axis"])
    np.testing.assert_allclose(ax_r, ax_l * [-1, -1, 1], atol=1e-15)
    assert rot["axis_angle"]["angle"] == pytest.approx(left["axis_angle"]["angle"], abs=1e-15)
    cl, cr = np.array(left["cardan"]["angles"]), np.array(rot["cardan"]["angles"])
    np.testing.assert_allclose(cr, cl * [-1, -1, 1], atol=1e-15)


def test_gimbal_lock_is_flagged(client: TestClient) -> None:
    out = convert(client, {"unit": "deg", "rotation": {"type": "cardan", "angles": [10, 90, 20]},
                           "to": ["cardan"]})  # fmt: skip
    cardan = out["rotation"]["cardan"]
    assert cardan["gimbal_lock"] is True
    assert cardan["angles"][2] == 0
    assert cardan["angles"][0] == pytest.approx(-10.0, abs=1e-12)  # only θx − θz is determined


def test_orthonormalize_repairs_a_slightly_off_matrix(client: TestClient) -> None:
    M = (np.eye(3) * 1.001).tolist()
    problem(client.post("/v1/convert", json={"rotation": {"type": "matrix", "matrix": M}}),
            422, "not-orthogonal")  # fmt: skip
    out = convert(client, {"rotation": {"type": "matrix", "matrix": M, "orthonormalize": True},
                           "to": ["matrix"]})  # fmt: skip
    np.testing.assert_allclose(out["rotation"]["matrix"], np.eye(3), atol=1e-15)


def test_batch_limit(small_client: TestClient) -> None:
    r = {"type": "cardan", "angles": [0, 0, 0]}
    assert small_client.post("/v1/convert", json={"rotations": [r] * 3}).status_code == 200
    body = problem(small_client.post("/v1/convert", json={"rotations": [r] * 4}), 413,
                   "limit-exceeded")  # fmt: skip
    assert body["errors"][0]["loc"] == ["body", "rotations"]
    assert "limit of 3" in body["detail"]


def test_outputs_have_no_negative_zero(client: TestClient) -> None:
    r = client.post("/v1/convert", json={"rotation": {"type": "quaternion", "w": 1, "x": -0.0,
                                                      "y": 0, "z": -0.0}})  # fmt: skip
    assert "-0.0" not in r.text


@pytest.mark.parametrize("angle", [180.0, 179.9999999, 1e-9, 90.0, -270.0])
def test_degree_paths_match_scipy_near_pi_tiny_and_gimbal(client: TestClient, angle: float) -> None:
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    ref = Rotation.from_rotvec(axis * angle, degrees=True)
    body = {"unit": "deg", "preset": "scipy", "to": ["quaternion", "rotation_vector",
            "axis_angle", "cardan"], "rotations": [
            {"type": "axis_angle", "axis": list(axis), "angle": angle},
            {"type": "rotation_vector", "vector": list(axis * angle)},
            {"type": "cardan", "angles": [10.0, angle, -20.0]}]}  # fmt: skip
    out = convert(client, body)["rotations"]
    expected = ref.as_quat()[[3, 0, 1, 2]]
    for o in out[:2]:
        assert rotation_distance(quat(o["quaternion"]), expected) < 1e-12
        rv = np.array(o["rotation_vector"])
        assert rotation_distance(from_rotvec_deg(rv), expected) < 1e-12
        aa = o["axis_angle"]
        assert 0 <= aa["angle"] <= 180
        assert (
            rotation_distance(from_rotvec_deg(np.array(aa["axis"]) * aa["angle"]), expected) < 1e-12
        )
    cardan_ref = Rotation.from_euler("xyz", [10.0, angle, -20.0], degrees=True)
    assert rotation_distance(quat(out[2]["quaternion"]), cardan_ref.as_quat()[[3, 0, 1, 2]]) < 1e-12
    back = out[2]["cardan"]["angles"]
    tol = 2e-7 if out[2]["cardan"]["gimbal_lock"] else 1e-12  # radians (documented band)
    assert rotation_distance(Rotation.from_euler("xyz", back, degrees=True).as_quat()[[3, 0, 1, 2]],
                             cardan_ref.as_quat()[[3, 0, 1, 2]]) < tol  # fmt: skip


def from_rotvec_deg(v: np.ndarray) -> np.ndarray:
    q: np.ndarray = Rotation.from_rotvec(v, degrees=True).as_quat()[[3, 0, 1, 2]]
    return q


def test_a_full_batch_takes_the_blocked_path_and_matches_scipy(client: TestClient) -> None:
    q = random_quaternions(10_000, seed=33)  # above the core's direct-call size (8192 items)
    body = {"preset": "scipy", "to": ["matrix", "euler", "rotation_vector"],
            "euler": {"sequence": "zyz", "frame": "intrinsic"},
            "rotations": [{"type": "quaternion", "w": w, "x": x, "y": y, "z": z}
                          for w, x, y, z in q.tolist()]}  # fmt: skip
    out = convert(client, body)["rotations"]
    ref = Rotation.from_quat(q[:, [1, 2, 3, 0]])
    np.testing.assert_allclose(np.array([o["matrix"] for o in out]), ref.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(np.array([o["rotation_vector"] for o in out]), ref.as_rotvec(),
                               atol=1e-12)  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        expected = ref.as_euler("ZYZ")
    assert angle_difference(np.array([o["euler"]["angles"] for o in out]), expected).max() < 1e-12
