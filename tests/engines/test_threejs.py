"""three.js (r187, run under node) against the service with preset `threejs`.

three.js's `new Euler(x, y, z, order)` is intrinsic, the letters in application order (default
'XYZ'); its axes are RUB, its matrices act on column vectors and are stored column-major. For
several hundred random and near-gimbal-lock triples the service must give three.js's own
quaternion (up to sign), matrix and rotated points to 1e-12, and its Euler output must
recompose, through three.js, to the same rotation.
"""

from __future__ import annotations

import numpy as np
import pytest
from fastapi.testclient import TestClient

from . import node
from .common import (
    POINTS,
    column_major,
    convert,
    from_xyzw,
    rotate,
    same_sign,
    triples,
    wxyz,
)

PRESET = {"preset": "threejs", "to": ["quaternion", "matrix", "euler"]}


def test_default_euler_gives_threejs_quaternion_matrix_and_points(client: TestClient) -> None:
    angles = triples(seed=1, middle=1)
    engine = node.run("three", "euler", angles.tolist(), POINTS)
    rotations = [{"type": "euler", "angles": {"x": x, "y": y, "z": z}} for x, y, z in angles]
    out = convert(client, PRESET, rotations)
    q = wxyz(out)
    q_engine = from_xyzw([e["q"] for e in engine])
    assert np.abs(same_sign(q_engine, q) - q).max() < 1e-12
    M = np.array([o["matrix"] for o in out])
    assert np.abs(column_major([e["m"] for e in engine]) - M).max() < 1e-12
    for rotation, e in zip(rotations[::3], engine[::3], strict=True):
        points = rotate(client, {"preset": "threejs"}, rotation)
        for way in range(3):  # applyQuaternion, applyMatrix4, applyEuler
            assert np.abs(np.array([p[way] for p in e["points"]]) - points).max() < 1e-12
    # the service's Euler output, put into three.js's Euler, is the same rotation (to 2e-7 rad
    # where it reports gimbal lock: within 1e-7 of it the third angle is set to 0)
    assert all(o["euler"]["sequence"] == "xyz" and o["euler"]["frame"] == "intrinsic" for o in out)
    back = node.run("three", "euler", [o["euler"]["angles"] for o in out], [])
    error = np.abs(same_sign(from_xyzw([e["q"] for e in back]), q) - q).max(axis=1)
    locked = np.array([o["euler"]["gimbal_lock"] for o in out])
    assert locked.sum() >= 20 and error[~locked].max() < 1e-12 and error[locked].max() < 2e-7


@pytest.mark.parametrize("order", ["XZY", "YXZ", "YZX", "ZXY", "ZYX"])
def test_every_other_order_is_intrinsic_in_application_order(
    client: TestClient, order: str
) -> None:
    sequence = order.lower()
    angles = triples(seed=ord(order[0]) + 7 * ord(order[1]), middle=1, n=80)
    engine = node.run("three", "euler", angles.tolist(), [], order=order)
    rotations = [
        {"type": "euler", "sequence": sequence, "frame": "intrinsic",
         "angles": {"x": x, "y": y, "z": z}}
        for x, y, z in angles
    ]  # fmt: skip
    out = convert(client, PRESET, rotations)
    q = wxyz(out)
    q_engine = from_xyzw([e["q"] for e in engine])
    assert np.abs(same_sign(q_engine, q) - q).max() < 1e-12
    M = np.array([o["matrix"] for o in out])
    assert np.abs(column_major([e["m"] for e in engine]) - M).max() < 1e-12


def test_threejs_reads_the_services_quaternions(client: TestClient) -> None:
    """A quaternion the service writes in the threejs preset, given to three.js's Quaternion
    (x, y, z, w), makes three.js's matrix the service's matrix."""
    rng = np.random.default_rng(5)
    rotations = [
        {"type": "rotation_vector", "vector": v} for v in rng.normal(size=(100, 3)).tolist()
    ]
    out = convert(client, PRESET, rotations)
    q = wxyz(out)
    engine = node.run("three", "quaternion", q[:, [1, 2, 3, 0]].tolist(), [])
    M = np.array([o["matrix"] for o in out])
    assert np.abs(column_major([e["m"] for e in engine]) - M).max() < 1e-12
