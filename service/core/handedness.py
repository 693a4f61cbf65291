"""Left-handed <-> right-handed coordinates (CONVENTIONS.md section 1).

Switching handedness mirrors z: a point (x, y, z) becomes (x, y, −z) and a rotation R becomes
S R S with S = diag(1, 1, −1). Every function here is its own inverse, so the same call converts
in either direction.
"""

from __future__ import annotations

import numpy as np

from ._arrays import Array
from .euler import check_sequence

_MIRROR_POINT = np.array([1.0, 1.0, -1.0])
_MIRROR_QUATERNION = np.array([1.0, -1.0, -1.0, 1.0])
_S = np.diag(_MIRROR_POINT)
_S4 = np.diag([1.0, 1.0, -1.0, 1.0])


def mirror_points(points: Array) -> Array:
    """(x, y, z) -> (x, y, −z); shape (..., 3). Also right for translations."""
    result: Array = points * _MIRROR_POINT
    return result


def mirror_axial(v: Array) -> Array:
    """(x, y, z) -> (−x, −y, z) for axial vectors, shape (..., 3): rotation vectors, angular
    velocities and angular momenta (v -> −S v, since a mirror reverses the sense of turning)."""
    result: Array = v * _MIRROR_QUATERNION[1:]
    return result


def mirror_quaternion(q: Array) -> Array:
    """(w, x, y, z) -> (w, −x, −y, z); shape (..., 4)."""
    result: Array = q * _MIRROR_QUATERNION
    return result


def mirror_matrix(R: Array) -> Array:
    """R -> S R S with S = diag(1, 1, −1); either vector convention, shape (..., 3, 3)."""
    result: Array = _S @ R @ _S
    return result


def mirror_axis_angle(axis: Array, angle: Array) -> tuple[Array, Array]:
    """(axis (x, y, z), θ) -> (axis (−x, −y, z), θ). Rotation vectors use the same rule."""
    return mirror_axial(axis), angle


def mirror_euler(angles: Array, sequence: str) -> Array:
    """Angles about x and y change sign, angles about z keep theirs (any sequence and frame)."""
    axes = check_sequence(sequence, "extrinsic")
    result: Array = angles * np.array([-1.0 if a < 2 else 1.0 for a in axes])
    return result


def mirror_transform(M: Array) -> Array:
    """M -> S M S with S = diag(1, 1, −1, 1) for 4x4 transforms (..., 4, 4), either vector
    convention: the 3x3 part is mirrored as a matrix and the translation as a point."""
    result: Array = _S4 @ M @ _S4
    return result
