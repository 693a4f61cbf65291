"""Shared by the engine-oracle tests: angle triples, the service's answers in a preset, and the
engines' matrices and quaternions read into the service's (w, x, y, z) and column form."""

from __future__ import annotations

from typing import Any

import numpy as np
from fastapi.testclient import TestClient

from ..helpers import Array

#: points the engines and the service rotate (a unit axis each, and two general points)
POINTS = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.3, -1.2, 2.5], [-4.0, 0.5, 1.0]]


def triples(seed: int, middle: int, n: int = 300, middle_limit: float = np.pi / 2) -> Array:
    """``n`` angle triples (radians): three quarters uniform in [-π, π] (the ``middle`` angle,
    the one that locks, in [-``middle_limit``, ``middle_limit``]), a quarter at or near gimbal
    lock (the middle angle at ±π/2 and within 1e-12 ... 3e-3 of it) or at 0, ±π/2 and ±π."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-np.pi, np.pi, size=(n, 3))
    a[:, middle] = rng.uniform(-middle_limit, middle_limit, size=n)
    special = n // 4
    offsets = np.array([0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3, -1e-3, 3e-3, -3e-3])
    signs = rng.choice([-1.0, 1.0], size=special)
    a[:special, middle] = signs * (np.pi / 2) + rng.choice(offsets, size=special)
    grid = np.array([0.0, np.pi / 2, -np.pi / 2, np.pi, -np.pi])
    corners = rng.choice(grid, size=(special // 3, 3))
    a[special : special + len(corners)] = corners
    return a


def convert(client: TestClient, body: dict[str, Any], rotations: list[dict[str, Any]]) -> list[Any]:
    """The service's answers for a batch of rotations, in the forms of ``body["to"]``."""
    r = client.post("/v1/convert", json={**body, "rotations": rotations})
    assert r.status_code == 200, r.text
    answer: list[Any] = r.json()["rotations"]
    return answer


def rotate(client: TestClient, body: dict[str, Any], rotation: dict[str, Any]) -> Array:
    r = client.post("/v1/rotate", json={**body, "rotation": rotation, "points": POINTS})
    assert r.status_code == 200, r.text
    return np.array(r.json()["points"])


def wxyz(answers: list[Any]) -> Array:
    return np.array([[a["quaternion"][k] for k in "wxyz"] for a in answers])


def from_xyzw(q: Any) -> Array:
    """(x, y, z, w), as every engine but Blender and GLM orders it, -> (w, x, y, z)."""
    out: Array = np.asarray(q, dtype=float)[..., [3, 0, 1, 2]]
    return out


def same_sign(q: Array, reference: Array) -> Array:
    """``q`` with each row's sign that of ``reference``'s (q and -q are the same rotation)."""
    flip = np.sum(q * reference, axis=-1) < 0
    out: Array = np.where(flip[..., None], -q, q)
    return out


def column_major(m: Any) -> Array:
    """3x3 of a 4x4 stored column-major (three.js elements, GLM): M[row][col] = e[4 col + row]."""
    out: Array = np.asarray(m, dtype=float).reshape(-1, 4, 4).transpose(0, 2, 1)[:, :3, :3]
    return out


def row_major(m: Any) -> Array:
    """3x3 of a 4x4 stored row-major (Babylon's m[4 row + col])."""
    out: Array = np.asarray(m, dtype=float).reshape(-1, 4, 4)[:, :3, :3]
    return out
