"""The helpers that write rotations: the exact JSON they stand for, and clear errors for
values of the wrong shape (the service judges everything else)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from rotation_client import (
    axis_angle,
    cardan,
    davenport,
    euler,
    matrix,
    mrp,
    quaternion,
    quaternions,
    rotation_vector,
    srt,
    transform_matrix,
    ypr,
)


def test_helpers_write_the_documented_json() -> None:
    m = np.array([[0.0, 1, 0], [-1, 0, 0], [0, 0, 1]])
    assert cardan(np.float32(1), 2, 3.5) == {"type": "cardan", "angles": [1.0, 2.0, 3.5]}
    assert euler("zyx", (1, 2, 3), frame="intrinsic") == {
        "type": "euler",
        "angles": [1.0, 2.0, 3.0],
        "sequence": "zyx",
        "frame": "intrinsic",
    }
    assert euler(None, {"y": 2, "x": 1}) == {"type": "euler", "angles": {"y": 2.0, "x": 1.0}}
    assert axis_angle(np.array([0, 0, 2]), 90) == {
        "type": "axis_angle",
        "axis": [0.0, 0.0, 2.0],
        "angle": 90.0,
    }
    assert rotation_vector([0, 0, np.pi]) == {"type": "rotation_vector", "vector": [0, 0, np.pi]}
    assert quaternion(1, 0, 0, 0) == {"type": "quaternion", "w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}
    assert matrix(m) == {"type": "matrix", "matrix": m.tolist()}
    assert matrix(m, orthonormalize=True)["orthonormalize"] is True
    assert ypr(1, 2, 3) == {"type": "ypr", "yaw": 1.0, "pitch": 2.0, "roll": 3.0}
    assert mrp([0, 0, 0.5]) == {"type": "mrp", "vector": [0, 0, 0.5]}
    assert davenport(np.eye(3), [1, 2, 3], frame="extrinsic") == {
        "type": "davenport",
        "axes": np.eye(3).tolist(),
        "frame": "extrinsic",
        "angles": [1.0, 2.0, 3.0],
    }
    assert srt(cardan(0, 0, 1)) == {"type": "srt", "rotation": cardan(0, 0, 1)}
    assert transform_matrix(np.eye(4)) == {"type": "matrix", "matrix": np.eye(4).tolist()}
    # plain JSON, Python floats only
    json.dumps([cardan(np.float64(1), 2, 3), axis_angle(np.ones(3, np.float32), np.int64(1))])


def test_quaternion_batches_name_their_component_order() -> None:
    xyzw = np.array([[0.0, 0, 1, 1], [1, 2, 3, 4]])
    batch = quaternions(xyzw, order="xyzw")
    assert batch.wxyz.tolist() == [[1, 0, 0, 1], [4, 1, 2, 3]]
    assert batch.to_json()[1] == {"type": "quaternion", "w": 4.0, "x": 1.0, "y": 2.0, "z": 3.0}
    assert quaternions(xyzw, order="wxyz").wxyz.tolist() == xyzw.tolist()
    assert len(quaternions(np.empty((0, 4)), order="wxyz")) == 0


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: axis_angle([0, 1], 1), r"axis must have shape \(3,\), not \(2,\)"),
        (lambda: rotation_vector([[0, 0, 1]]), r"rotation vector must have shape \(3,\)"),
        (lambda: matrix(np.eye(4)), r"matrix must have shape \(3, 3\), not \(4, 4\)"),
        (lambda: euler("zyx", [1, 2, 3, 4]), r"euler angles must have shape \(3,\)"),
        (lambda: transform_matrix(np.eye(3)), r"transform matrix must have shape \(4, 4\)"),
        (lambda: srt(cardan(0, 0, 0), scale=[1, 2]), r"scale must have shape \(3,\)"),
        (lambda: quaternions(np.ones((3, 3)), order="wxyz"), r"shape \(N, 4\), not \(3, 3\)"),
        (lambda: quaternions(np.ones((3, 4)), order="xywz"),  # type: ignore[arg-type]
         r"order must be 'wxyz' or 'xyzw'"),
    ],
)  # fmt: skip
def test_wrong_shapes_are_value_errors(make: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        make()  # type: ignore[operator]
