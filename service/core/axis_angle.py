"""Rotation about an arbitrary axis (docs/conventions.md §5) and rotation vectors.

A positive angle turns by the left-hand rule in a left-handed system and by the right-hand rule in
a right-handed one; the numbers are the same in both. A rotation vector is axis · angle.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import matrix
from ._arrays import Array, as_array, blockwise, safe_norm, unit
from .errors import NonFiniteError, first_index
from .quaternion import canonical, rotation_angle

#: Axis reported for the identity rotation, whose axis is undefined.
IDENTITY_AXIS = (1.0, 0.0, 0.0)

# Below this angle sin(θ/2)/θ and θ/sin(θ/2) are evaluated by their Taylor series, which are
# exact to rounding there (next term ~θ⁶ < 1e-18) and avoid 0/0.
_SMALL = 1e-3


def to_quaternion(axis: Any, angle: Any) -> Array:
    """Quaternion (cos θ/2; n sin θ/2) of a rotation by ``angle`` (radians) about ``axis``.

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Any non-zero length; normalised here.
    angle : array_like, shape (...)
        Radians; broadcasts with the batch axes of ``axis``.

    Raises
    ------
    ZeroNormError
        The axis has zero length.
    """
    n = unit(as_array(axis, (3,), "axis"), "axis")
    half = 0.5 * as_array(angle, (), "angle")
    return np.concatenate([np.cos(half)[..., None], n * np.sin(half)[..., None]], axis=-1)


@blockwise(1)
def from_quaternion(q: Array) -> tuple[Array, Array]:
    """Axis and angle of unit quaternions, with the angle in [0, π].

    The quaternion's sign is chosen so that w >= 0 (the angle is then at most π). The identity
    has no axis; :data:`IDENTITY_AXIS` is reported for it.

    Returns
    -------
    axis : ndarray, shape (..., 3)
        Unit axes.
    angle : ndarray, shape (...)
    """
    q = canonical(q)
    s = safe_norm(q[..., 1:])
    angle = 2.0 * np.arctan2(s, q[..., 0])  # quaternion.rotation_angle, with |v| at hand
    safe = np.where(s > 0, s, 1.0)
    axis = np.where((s > 0)[..., None], q[..., 1:] / safe[..., None], np.array(IDENTITY_AXIS))
    return axis, angle


def to_matrix(axis: Any, angle: Any, *, vectors: matrix.Vectors) -> Array:
    """The arbitrary-axis rotation matrix of the design document (its ``radtomat``).

    With c = cos θ, s = sin θ and the unit axis (x, y, z), the row-convention matrix is ::

        [[x²(1-c)+c,   xy(1-c)+zs,  xz(1-c)-ys],
         [xy(1-c)-zs,  y²(1-c)+c,   yz(1-c)+xs],
         [xz(1-c)+ys,  yz(1-c)-xs,  z²(1-c)+c ]]

    This is equation (26) with its misprinted element [0][2] corrected (minus, as in the
    document's R code), the transpose of the usual Rodrigues matrix. It equals
    ``matrix.from_quaternion(to_quaternion(axis, angle))``; it is kept as a direct formula
    because it is the document's own and because angular-velocity integration applies it.
    """
    x, y, z = np.moveaxis(unit(as_array(axis, (3,), "axis"), "axis"), -1, 0)
    theta = as_array(angle, (), "angle")
    c, s = np.cos(theta), np.sin(theta)
    C = 1.0 - c
    R = np.stack(
        [
            np.stack([x * x * C + c, x * y * C + z * s, x * z * C - y * s], axis=-1),
            np.stack([x * y * C - z * s, y * y * C + c, y * z * C + x * s], axis=-1),
            np.stack([x * z * C + y * s, y * z * C - x * s, z * z * C + c], axis=-1),
        ],
        axis=-2,
    )
    return matrix.from_column(matrix.to_column(R, "row"), vectors)


def rotvec_to_quaternion(vector: Any) -> Array:
    """Quaternions of rotation vectors r = axis · angle (radians); r = 0 is the identity.

    Parameters
    ----------
    vector : array_like, shape (..., 3)
    """
    r = as_array(vector, (3,), "vector")
    theta = safe_norm(r)
    if not np.all(np.isfinite(theta)):
        index = first_index(~np.isfinite(theta))
        raise NonFiniteError("vector is too long: its length overflows float64", field="vector",
                             index=index)  # fmt: skip
    return _rotvec_to_quaternion(r)


@blockwise(1)
def _rotvec_to_quaternion(r: Array) -> Array:
    theta = safe_norm(r)
    small = theta < _SMALL
    t2 = np.where(small, theta, 0.0) ** 2
    safe = np.where(small, 1.0, theta)
    # sin(θ/2)/θ = 1/2 − θ²/48 + θ⁴/3840 − …
    scale = np.where(small, 0.5 - t2 / 48.0 + t2 * t2 / 3840.0, np.sin(0.5 * safe) / safe)
    return np.concatenate([np.cos(0.5 * theta)[..., None], r * scale[..., None]], axis=-1)


@blockwise(1)
def quaternion_to_rotvec(q: Array) -> Array:
    """Rotation vectors (angle in [0, π]) of unit quaternions.

    Returns
    -------
    ndarray, shape (..., 3)
    """
    q = canonical(q)
    theta = rotation_angle(q)
    small = theta < _SMALL
    t2 = theta * theta
    safe = np.where(small, 1.0, np.sin(0.5 * theta))
    # θ/sin(θ/2) = 2 + θ²/12 + 7θ⁴/2880 + …
    scale = np.where(small, 2.0 + t2 / 12.0 + 7.0 * t2 * t2 / 2880.0, theta / safe)
    result: Array = q[..., 1:] * scale[..., None]
    return result
