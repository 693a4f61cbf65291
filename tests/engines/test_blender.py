"""Blender's own maths module, mathutils 3.3 (a test-only extra), against preset `blender`.

`mathutils.Euler((x, y, z), 'XYZ')` (Blender's default rotation mode) turns about x, then y,
then z, about the fixed axes; every Blender order names extrinsic turns in application order.
Axes RFU, column vectors (`Matrix @ Vector`), `Quaternion((w, x, y, z))`. mathutils computes
in float32, so against it the service must agree to 2e-6; against the float64 construction of
the same rotation (scipy's `from_euler("xyz", ...)`, docs/conventions.md §11) to 1e-12.
"""

from __future__ import annotations

import mathutils  # a test extra of pyproject.toml; ./dev builds it (see there)
import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation

from ..helpers import rotation_distance
from .common import POINTS, convert, rotate, same_sign, triples, wxyz

PRESET = {"preset": "blender", "to": ["quaternion", "matrix", "euler"]}


def blender(
    angles: np.ndarray, order: str = "XYZ"
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """mathutils' quaternions (w, x, y, z), matrices and rotated POINTS of Euler triples."""
    quaternions, matrices, points = [], [], []
    for a in angles:
        e = mathutils.Euler(a.tolist(), order)
        quaternions.append(list(e.to_quaternion()))
        M = e.to_matrix()
        matrices.append([list(row) for row in M])
        points.append(np.array([list(M @ mathutils.Vector(p)) for p in POINTS]))
    return np.array(quaternions), np.array(matrices), points


def test_default_euler_gives_blenders_quaternion_matrix_and_points(client: TestClient) -> None:
    angles = triples(seed=4, middle=1)
    q_engine, M_engine, p_engine = blender(angles)
    rotations = [{"type": "euler", "angles": {"x": x, "y": y, "z": z}} for x, y, z in angles]
    out = convert(client, PRESET, rotations)
    q = wxyz(out)
    assert np.abs(same_sign(q_engine, q) - q).max() < 2e-6  # float32
    M = np.array([o["matrix"] for o in out])
    assert np.abs(M_engine - M).max() < 2e-6
    for rotation, points in zip(rotations[::3], p_engine[::3], strict=True):
        assert np.abs(points - rotate(client, {"preset": "blender"}, rotation)).max() < 2e-6 * 5
    # against the float64 construction, the service is exact
    ref = Rotation.from_euler("xyz", angles)
    assert rotation_distance(q, ref.as_quat()[:, [3, 0, 1, 2]]).max() < 1e-12
    assert np.abs(ref.as_matrix() - M).max() < 1e-12
    # evaluated at mathutils' own float32 angles, only mathutils' float32 arithmetic is left
    stored = np.array([list(mathutils.Euler(a.tolist(), "XYZ")) for a in angles])
    at_stored = wxyz(
        convert(client, PRESET, [{"type": "euler", "angles": list(a)} for a in stored])
    )
    assert np.abs(same_sign(q_engine, at_stored) - at_stored).max() < 2e-7
    # the service's Euler output is what Euler((x, y, z), 'XYZ') takes
    euler = np.array([o["euler"]["angles"] for o in out])
    assert all(o["euler"]["sequence"] == "xyz" and o["euler"]["frame"] == "extrinsic" for o in out)
    q_back, _, _ = blender(euler)
    assert np.abs(same_sign(q_back, q) - q).max() < 2e-6


@pytest.mark.parametrize("order", ["XZY", "YXZ", "YZX", "ZXY", "ZYX"])
def test_every_blender_order_is_extrinsic_in_application_order(
    client: TestClient, order: str
) -> None:
    angles = triples(seed=ord(order[0]) + 11 * ord(order[2]), middle=1, n=80)
    q_engine, M_engine, _ = blender(angles, order)
    rotations = [
        {"type": "euler", "sequence": order.lower(), "frame": "extrinsic",
         "angles": {"x": x, "y": y, "z": z}}
        for x, y, z in angles
    ]  # fmt: skip
    out = convert(client, PRESET, rotations)
    q = wxyz(out)
    assert np.abs(same_sign(q_engine, q) - q).max() < 2e-6
    assert np.abs(M_engine - np.array([o["matrix"] for o in out])).max() < 2e-6


def test_blender_reads_the_services_quaternions(client: TestClient) -> None:
    rng = np.random.default_rng(6)
    rotations = [
        {"type": "rotation_vector", "vector": v} for v in rng.normal(size=(100, 3)).tolist()
    ]
    out = convert(client, PRESET, rotations)
    for o in out:
        q = o["quaternion"]
        M = mathutils.Quaternion((q["w"], q["x"], q["y"], q["z"])).to_matrix()
        assert np.abs(np.array([list(r) for r in M]) - o["matrix"]).max() < 2e-6
