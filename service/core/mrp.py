"""Modified Rodrigues parameters (MRP): p = n tan(θ/4) for the rotation by θ about the unit axis n.

With θ in [0, π] (the quaternion's sign chosen so that w >= 0) |p| <= 1. Every finite vector is a
rotation: p and its shadow −p/|p|² are the same one (the turn by θ and by θ − 2π). MRP are
dimensionless and, like rotation vectors, axial: a mirror of the coordinates reverses them
(docs/conventions.md §1). scipy's ``Rotation.from_mrp`` / ``as_mrp``.

In quaternions (w, x, y, z): p = v / (1 + w), and q = ((1 − |p|²), 2p) / (1 + |p|²).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._arrays import Array, as_array, blockwise, components
from .quaternion import canonical


def to_quaternion(p: Any) -> Array:
    """Unit quaternions of MRP vectors.

    Parameters
    ----------
    p : array_like, shape (..., 3)
        Any finite vectors.

    Returns
    -------
    ndarray, shape (..., 4)
    """
    return _to_quaternion(as_array(p, (3,), "vector"))


@blockwise(1)
def _to_quaternion(p: Array) -> Array:
    # Vectors longer than 1 are replaced by their shadow −p/|p|², the same rotation: then
    # |p|² <= 1 never overflows, and 1 + |p|² loses nothing (|p| up to 1e308 is accepted).
    scale = np.max(np.abs(p), axis=-1, keepdims=True)
    safe = np.where(scale > 0, scale, 1.0)
    u = p / safe
    uu = np.sum(u * u, axis=-1, keepdims=True)  # |p|² = scale² uu, and uu >= 1 unless p = 0
    long = scale > 1.0 / np.sqrt(np.where(uu > 0, uu, 1.0))  # |p| > 1, without overflow
    shadow = -(u / np.where(long, uu, 1.0)) / np.where(long, scale, 1.0)  # −p/|p|²
    p = np.where(long, shadow, p)
    pp = np.sum(p * p, axis=-1, keepdims=True)
    result: Array = np.concatenate([1.0 - pp, 2.0 * p], axis=-1) / (1.0 + pp)
    return result


@blockwise(1)
def from_quaternion(q: Array) -> Array:
    """MRP vectors (|p| <= 1, the angle in [0, π]) of unit quaternions: p = v / (1 + w) for
    the sign of q with w >= 0 (for w = 0, the sign of :func:`quaternion.canonical`).

    Returns
    -------
    ndarray, shape (..., 3)
    """
    w, x, y, z = components(q)
    # v / (sign + w) = sign v / (1 + |w|): the canonical sign without flipping q itself
    d = np.where(w < 0, -1.0, 1.0) + w
    result: Array = np.stack([x / d, y / d, z / d], axis=-1)
    half = w == 0
    if half.any():  # half turns: p = ±v, the sign of the first non-zero component
        result = np.where(half[..., None], canonical(q)[..., 1:], result)
    return result
