"""GLM's own code, through PyGLM 2.8 (double precision; a test-only extra), against `opengl`.

`glm::quat(vec3(x, y, z))` (PyGLM `dquat(dvec3(...))`) is qz·qy·qx: x, then y, then z about the
fixed axes, the opengl preset's Euler angles; `mat3_cast` is the column matrix (stored m[col]
[row]) and `q * v` rotates a point. `quat(w, x, y, z)` takes the scalar first.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from fastapi.testclient import TestClient
from pyglm import glm

from .common import POINTS, convert, rotate, same_sign, triples, wxyz

PRESET = {"preset": "opengl", "to": ["quaternion", "matrix", "euler"]}


def matrix_of(m: Any) -> np.ndarray:
    """GLM's m[col][row] as a (row, col) array."""
    out: np.ndarray = np.array([[m[col][row] for col in range(3)] for row in range(3)])
    return out


def test_quat_of_euler_angles_gives_glms_quaternion_matrix_and_points(client: TestClient) -> None:
    angles = triples(seed=8, middle=1)
    rotations = [{"type": "euler", "angles": {"x": x, "y": y, "z": z}} for x, y, z in angles]
    out = convert(client, PRESET, rotations)
    q = wxyz(out)
    engine = [glm.dquat(glm.dvec3(*a)) for a in angles.tolist()]
    q_engine = np.array([[g.w, g.x, g.y, g.z] for g in engine])
    assert np.abs(same_sign(q_engine, q) - q).max() < 1e-12
    M = np.array([o["matrix"] for o in out])
    assert np.abs(np.array([matrix_of(glm.mat3_cast(g)) for g in engine]) - M).max() < 1e-12
    for rotation, g in zip(rotations[::3], engine[::3], strict=True):
        points = np.array([list(g * glm.dvec3(*p)) for p in POINTS])
        assert np.abs(points - rotate(client, {"preset": "opengl"}, rotation)).max() < 1e-12
    # GLM reads the service's quaternions and Euler outputs as the same rotations
    for o, qi in zip(out, q, strict=True):
        back = glm.dquat(*qi)  # quat(w, x, y, z)
        assert np.abs(matrix_of(glm.mat3_cast(back)) - o["matrix"]).max() < 1e-12
        recomposed = glm.dquat(glm.dvec3(*o["euler"]["angles"]))
        again = np.array([recomposed.w, recomposed.x, recomposed.y, recomposed.z])
        tolerance = 2e-7 if o["euler"]["gimbal_lock"] else 1e-12
        assert np.abs(same_sign(again, qi) - qi).max() < tolerance


def test_angle_axis(client: TestClient) -> None:
    rng = np.random.default_rng(9)
    for axis, angle in zip(rng.normal(size=(50, 3)), rng.uniform(-4, 4, size=50), strict=True):
        g = glm.angleAxis(float(angle), glm.normalize(glm.dvec3(*axis)))
        out = convert(client, PRESET, [{"type": "axis_angle", "axis": axis.tolist(),
                                        "angle": float(angle)}])  # fmt: skip
        q = wxyz(out)[0]
        assert np.abs(same_sign(np.array([g.w, g.x, g.y, g.z]), q) - q).max() < 1e-12
