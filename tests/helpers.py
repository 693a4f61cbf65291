"""Test helpers. Rotations are compared as rotations (q and -q are equal), not by components."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation, RotationSpline

from service.core.interpolation import SPLINE_MAX_ITERATIONS

Array = NDArray[np.float64]


def to_scipy(q: Array) -> Rotation:
    """scipy Rotation from (w, x, y, z) quaternions (scipy stores x, y, z, w)."""
    return Rotation.from_quat(np.asarray(q)[..., [1, 2, 3, 0]])


def from_scipy(r: Rotation) -> Array:
    """(w, x, y, z) quaternions of a scipy Rotation."""
    q: Array = r.as_quat()[..., [3, 0, 1, 2]]
    return q


class SettledSpline(RotationSpline):  # type: ignore[misc]
    """scipy's RotationSpline allowed the iterations the service takes: scipy stops after 10
    solves whether or not its own test (rate updates below 1e-9) has passed; the service goes on
    up to SPLINE_MAX_ITERATIONS while it fails. Where 10 suffice the two are the same spline."""

    MAX_ITER = SPLINE_MAX_ITERATIONS


def rotation_distance(p: Array, q: Array) -> Array:
    """Rotation angle between quaternions (..., 4), sign-insensitive: 4 asin(|p - q| / 2) with q
    on p's side of the sphere (accurate for tiny angles, unlike acos of the dot product)."""
    p = p / np.linalg.norm(p, axis=-1, keepdims=True)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    q = np.where((np.sum(p * q, axis=-1) < 0)[..., None], -q, q)
    d: Array = 4 * np.arcsin(np.minimum(1.0, np.linalg.norm(p - q, axis=-1) / 2))
    return d


def angle_difference(a: Array, b: Array) -> Array:
    """|a - b| wrapped to [0, pi]: angles that differ by 2 pi are the same."""
    d: Array = np.abs((np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi)
    return d


def random_quaternions(n: int, seed: int) -> Array:
    """Uniformly distributed unit quaternions (w, x, y, z)."""
    q = np.random.default_rng(seed).normal(size=(n, 4))
    out: Array = q / np.linalg.norm(q, axis=1, keepdims=True)
    return out


def problem(response: Any, status: int, type_: str) -> dict[str, Any]:
    """Assert a problem+json answer of ``status`` and problem ``type``; return its body."""
    assert response.status_code == status, response.text
    assert response.headers["content-type"] == "application/problem+json"
    body: dict[str, Any] = response.json()
    assert body["type"] == f"/problems/{type_}", body
    assert body["status"] == status
    assert set(body) == {"type", "title", "status", "detail", "instance", "errors"}
    return body


def post_ok(client: Any, path: str, body: dict[str, Any]) -> dict[str, Any]:
    """POST ``body`` as JSON; assert a 200 whose body has no ``null``; return the parsed body."""
    r = client.post(path, json=body)
    assert r.status_code == 200, r.text
    assert "null" not in r.text
    out: dict[str, Any] = r.json()
    return out


# The z mirror between left- and right-handed coordinates, written from its definition
# (docs/conventions.md §1), independently of the service's code.
MIRROR_Z = np.diag([1.0, 1.0, -1.0])


def mirror_points(p: Array) -> Array:
    """(x, y, z) -> (x, y, -z)."""
    out: Array = np.asarray(p) @ MIRROR_Z
    return out


def mirror_axial(v: Array) -> Array:
    """An axial vector (rotation vector, angular velocity) under the mirror: -S v."""
    out: Array = -mirror_points(v)
    return out


def mirror_quaternion(q: Array) -> Array:
    """(w, x, y, z) -> (w, -x, -y, z): the vector part is axial."""
    q = np.asarray(q)
    out: Array = np.concatenate([q[..., :1], mirror_axial(q[..., 1:])], axis=-1)
    return out
