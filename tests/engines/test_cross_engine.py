"""Poses moved between engines: the service's answer in the target engine's conventions must be
what the target engine itself computes for the mapped pose, and moving back must give the pose
it started from.

The changes of axes are written from the letters, as docs/conventions.md §11's table gives them
(a point (x, y, z) becomes ...): Unity RUF -> Blender RFU (x, z, y); three.js RUB -> Babylon RUF
(x, y, -z); Blender RFU -> three.js/glTF RUB (x, z, -y); Unreal FRU -> Unity RUF (y, z, x). The
target engine's code then checks the mapped rotation three ways: the matrix of the service's
quaternion, the rotation of the mapped points, and its own Euler (or yaw/pitch/roll) built from
the service's angle output.
"""

from __future__ import annotations

import mathutils
import numpy as np
from fastapi.testclient import TestClient

from . import node
from .common import POINTS, column_major, convert, from_xyzw, row_major, same_sign, triples, wxyz
from .test_documented import frotator_quaternion, hamilton_matrix, unity_euler_zxy

UNITY_TO_BLENDER = np.array([[1, 0, 0], [0, 0, 1], [0, 1, 0]], dtype=float)
THREE_TO_BABYLON = np.diag([1.0, 1.0, -1.0])
BLENDER_TO_THREE = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], dtype=float)
UNREAL_TO_UNITY = np.array([[0, 1, 0], [0, 0, 1], [1, 0, 0]], dtype=float)
ALL = ["quaternion", "matrix", "euler"]


def mapped(P: np.ndarray, R: np.ndarray) -> np.ndarray:
    out: np.ndarray = P @ R @ P.T
    return out


def test_unity_pose_in_blender_and_back(client: TestClient) -> None:
    a = np.degrees(triples(seed=31, middle=0, n=120))  # Unity (x, y, z), degrees
    R_unity = hamilton_matrix(unity_euler_zxy(*np.radians(a).T))
    expected = mapped(UNITY_TO_BLENDER, R_unity)
    given = [{"type": "euler", "angles": {"x": x, "y": y, "z": z}} for x, y, z in a]
    out = convert(client, {"preset": "unity", "output_preset": "blender", "to": ALL}, given)
    P, points = UNITY_TO_BLENDER, np.array(POINTS)
    for o, R, R_u in zip(out, expected, R_unity, strict=True):
        q = o["quaternion"]
        by_quaternion = mathutils.Quaternion((q["w"], q["x"], q["y"], q["z"])).to_matrix()
        assert np.abs(np.array([list(r) for r in by_quaternion]) - R).max() < 2e-6
        by_euler = mathutils.Euler(o["euler"]["angles"], "XYZ").to_matrix()
        assert np.abs(np.array([list(r) for r in by_euler]) - R).max() < 2e-6
        # Blender turning the mapped points = Unity's turned points, mapped (float32: 1e-5)
        turned = np.array([list(by_quaternion @ mathutils.Vector(P @ v)) for v in points])
        assert np.abs(turned - (P @ R_u @ points.T).T).max() < 1e-5
    # and back, from Blender's Euler output, to Unity's angles and quaternion
    blender = [{"type": "euler", "angles": o["euler"]["angles"]} for o in out]
    back = convert(client, {"preset": "blender", "output_preset": "unity", "to": ALL}, blender)
    q_unity = unity_euler_zxy(*np.radians(a).T)
    got = wxyz(back)
    locked = np.array([o["euler"]["gimbal_lock"] for o in out])
    error = np.abs(same_sign(q_unity, got) - got).max(axis=1)
    assert error[~locked].max() < 1e-12 and error[locked].max() < 2e-7
    keyed = np.array([[o["euler"]["by_axis"][k] for k in "xyz"] for o in back])
    again = unity_euler_zxy(*np.radians(keyed).T)  # Quaternion.Euler of the answer
    error = np.abs(same_sign(again, got) - got).max(axis=1)
    locked = np.array([o["euler"]["gimbal_lock"] for o in back])
    assert error[~locked].max() < 1e-12 and error[locked].max() < 2e-7


def test_threejs_pose_in_babylon_and_back(client: TestClient) -> None:
    a = triples(seed=32, middle=1, n=150)
    three = node.run("three", "euler", a.tolist(), POINTS)
    R_three = column_major([e["m"] for e in three])
    expected = mapped(THREE_TO_BABYLON, R_three)
    given = [{"type": "euler", "angles": list(t)} for t in a]
    out = convert(client, {"preset": "threejs", "output_preset": "babylon", "to": [*ALL, "ypr"]},
                  given)  # fmt: skip
    q = wxyz(out)
    # Babylon's own matrices: of the service's quaternion, of its mesh.rotation (Euler keyed by
    # axis) and of RotationYawPitchRoll(yaw, pitch, roll); Babylon stores v·M, the transpose
    by_q = node.run("babylon", "quaternion", q[:, [1, 2, 3, 0]].tolist(), [])
    keyed = [[o["euler"]["by_axis"][k] for k in "xyz"] for o in out]
    by_euler = node.run("babylon", "euler", keyed, [])
    ypr = [[o["ypr"][k] for k in ("yaw", "pitch", "roll")] for o in out]
    by_ypr = node.run("babylon", "ypr", ypr, [])
    locked = np.array([o["ypr"]["gimbal_lock"] for o in out])
    for engine, tolerance in ((by_q, 1e-12), (by_euler, 2e-7), (by_ypr, 2e-7)):
        error = np.abs(row_major([e["m"] for e in engine]).transpose(0, 2, 1) - expected)
        assert error.max(axis=(1, 2))[~locked].max() < 1e-12
        assert error.max() < tolerance
    # points: Babylon turning the mapped points = three.js's turned points, mapped
    P = THREE_TO_BABYLON
    mapped_points = (np.array(POINTS) @ P.T).tolist()
    babylon = node.run("babylon", "quaternion", q[:, [1, 2, 3, 0]].tolist(), mapped_points)
    for e3, eb in zip(three, babylon, strict=True):
        turned = np.array([p[2] for p in e3["points"]]) @ P.T  # three.js applyEuler, mapped
        assert np.abs(np.array([p[0] for p in eb["points"]]) - turned).max() < 1e-12
    # and back to three.js's Euler angles
    back = convert(
        client,
        {"preset": "babylon", "output_preset": "threejs", "to": ALL},
        [{"type": "ypr", "yaw": y, "pitch": p, "roll": r} for y, p, r in ypr],
    )
    q_three = from_xyzw([e["q"] for e in three])
    got = wxyz(back)
    error = np.abs(same_sign(q_three, got) - got).max(axis=1)
    assert error[~locked].max() < 1e-12 and error[locked].max() < 2e-7


def test_blender_pose_as_a_gltf_node_rotation_read_by_threejs(client: TestClient) -> None:
    a = triples(seed=33, middle=1, n=150)
    R_blender = np.array([[list(r) for r in mathutils.Euler(t.tolist(), "XYZ").to_matrix()]
                          for t in a])  # fmt: skip
    expected = mapped(BLENDER_TO_THREE, R_blender)
    out = convert(client, {"preset": "blender", "output_preset": "gltf", "to": ["quaternion"]},
                  [{"type": "euler", "angles": list(t)} for t in a])  # fmt: skip
    q = wxyz(out)  # glTF's rotation is [x, y, z, w]; three.js loads it as it is
    three = node.run("three", "quaternion", q[:, [1, 2, 3, 0]].tolist(), POINTS)
    assert np.abs(column_major([e["m"] for e in three]) - expected).max() < 2e-6  # float32 Blender
    # glTF and three.js share their coordinates: the node rotation is three.js's quaternion
    same = convert(
        client,
        {"preset": "gltf", "output_preset": "threejs", "to": ["quaternion"]},
        [{"type": "quaternion", "w": w, "x": x, "y": y, "z": z} for w, x, y, z in q],
    )
    assert np.abs(wxyz(same) - q).max() < 1e-15


def test_unreal_frotator_in_unity_and_back(client: TestClient) -> None:
    a = np.degrees(triples(seed=34, middle=1, n=150))  # (yaw, pitch, roll)
    yaw, pitch, roll = a.T
    R_unreal = hamilton_matrix(frotator_quaternion(pitch, yaw, roll))
    expected = mapped(UNREAL_TO_UNITY, R_unreal)
    rotators = [{"type": "ypr", "yaw": y, "pitch": p, "roll": r} for y, p, r in a]
    out = convert(client, {"preset": "unreal", "output_preset": "unity", "to": ALL}, rotators)
    keyed = np.array([[o["euler"]["by_axis"][k] for k in "xyz"] for o in out])
    R_unity = hamilton_matrix(unity_euler_zxy(*np.radians(keyed).T))  # Quaternion.Euler(x, y, z)
    locked = np.array([o["euler"]["gimbal_lock"] for o in out])
    error = np.abs(R_unity - expected).max(axis=(1, 2))
    assert error[~locked].max() < 1e-12 and error[locked].max() < 4e-7
    back = convert(
        client,
        {"preset": "unity", "output_preset": "unreal", "to": ["ypr"]},
        [{"type": "euler", "angles": {"x": x, "y": y, "z": z}} for x, y, z in keyed],
    )
    got = np.array([[o["ypr"][k] for k in ("yaw", "pitch", "roll")] for o in back])
    regular = ~locked & (np.abs(pitch) < 90 - 1e-4)
    wrapped = (got - a + 180) % 360 - 180
    assert np.abs(wrapped[regular]).max() < 1e-9
