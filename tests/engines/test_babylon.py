"""Babylon.js (@babylonjs/core 9.37, run under node, 64-bit matrices) against preset `babylon`.

Babylon's default scene is left-handed RUF with row vectors (`TransformCoordinates`: v·M,
`Matrix.m` row-major). `Quaternion.RotationYawPitchRoll(yaw, pitch, roll)` is the preset's ypr
(y, then the new x, then the new z, all signs +) and `mesh.rotation = (x, y, z)`
(`Quaternion.FromEulerAngles`) its Euler angles keyed by axis.
"""

from __future__ import annotations

import numpy as np
from fastapi.testclient import TestClient

from . import node
from .common import POINTS, convert, from_xyzw, rotate, row_major, same_sign, triples, wxyz

PRESET = {"preset": "babylon", "to": ["quaternion", "matrix", "ypr", "euler"]}


def test_yaw_pitch_roll_gives_babylons_quaternion_matrix_and_points(client: TestClient) -> None:
    angles = triples(seed=2, middle=1)  # (yaw, pitch, roll); pitch locks
    engine = node.run("babylon", "ypr", angles.tolist(), POINTS)
    rotations = [{"type": "ypr", "yaw": a, "pitch": b, "roll": c} for a, b, c in angles]
    out = convert(client, PRESET, rotations)
    q = wxyz(out)
    assert np.abs(same_sign(from_xyzw([e["q"] for e in engine]), q) - q).max() < 1e-12
    M = np.array([o["matrix"] for o in out])  # row vectors, as Babylon's m
    assert np.abs(row_major([e["m"] for e in engine]) - M).max() < 1e-12
    for rotation, e in zip(rotations[::3], engine[::3], strict=True):
        points = rotate(client, {"preset": "babylon"}, rotation)
        assert np.abs(np.array([p[0] for p in e["points"]]) - points).max() < 1e-12
    # the ypr output gives the angles back where they are determined
    ypr = np.array([[o["ypr"][k] for k in ("yaw", "pitch", "roll")] for o in out])
    locked = np.array([o["ypr"]["gimbal_lock"] for o in out])
    assert locked.sum() >= 20
    wrapped = (ypr - angles + np.pi) % (2 * np.pi) - np.pi
    regular = ~locked & (np.abs(angles[:, 1]) < np.pi / 2 - 1e-6)
    assert np.abs(wrapped[regular]).max() < 1e-9  # angles near ±π wrap
    # and Babylon reads them back as the same rotation (2e-7 rad inside the lock band)
    back = node.run("babylon", "ypr", ypr.tolist(), [])
    error = np.abs(same_sign(from_xyzw([e["q"] for e in back]), q) - q).max(axis=1)
    assert error[~locked].max() < 1e-12 and error[locked].max() < 2e-7


def test_mesh_rotation_is_the_euler_angles_keyed_by_axis(client: TestClient) -> None:
    angles = triples(seed=3, middle=0)  # (x, y, z); x is the pitch that locks
    engine = node.run("babylon", "euler", angles.tolist(), POINTS)
    rotations = [{"type": "euler", "angles": {"x": x, "y": y, "z": z}} for x, y, z in angles]
    out = convert(client, PRESET, rotations)
    q = wxyz(out)
    assert np.abs(same_sign(from_xyzw([e["q"] for e in engine]), q) - q).max() < 1e-12
    M = np.array([o["matrix"] for o in out])
    assert np.abs(row_major([e["m"] for e in engine]) - M).max() < 1e-12
    # the Euler output keyed by axis is what mesh.rotation takes
    keyed = [[o["euler"]["by_axis"][a] for a in "xyz"] for o in out]
    back = node.run("babylon", "euler", keyed, [])
    error = np.abs(same_sign(from_xyzw([e["q"] for e in back]), q) - q).max(axis=1)
    locked = np.array([o["euler"]["gimbal_lock"] for o in out])
    assert error[~locked].max() < 1e-12 and error[locked].max() < 2e-7
