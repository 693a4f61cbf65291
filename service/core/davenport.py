"""Davenport angles: three turns about three given axes, each perpendicular to the next.

Euler angles are the special case of coordinate axes; Davenport's generalisation lets the axes be
any unit vectors n₁, n₂, n₃ with n₁ ⊥ n₂ and n₂ ⊥ n₃ (n₁ and n₃ at any angle λ). Angles are in
axis order. ``extrinsic``: about the fixed axes, n₁ first, q = q₃ q₂ q₁; ``intrinsic``: about the
body's axes as they move, q = q₁ q₂ q₃, with qᵢ the turn by aᵢ about nᵢ. This is scipy's
``Rotation.from_davenport`` / ``as_davenport`` (its orthogonality test and 1e-7 tolerance, its
angle ranges).

From a rotation to angles: the general form of Bernardes & Viollet, "Quaternion to Euler angles
conversion: A direct, general and computationally efficient method", PLoS ONE 17(11), 2022 (the
method of :func:`service.core.euler.from_quaternion`, with the axes' angle λ for π/2). The outer
angles are in [−π, π); the middle one in [−λ, π − λ] for the axes' angle λ in [0, π] (negated
where scipy reverses the second axis to make λ non-negative). At gimbal lock (the middle turn
within 1e-7 of its singular values) the third angle is 0 and the flag is raised.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import axis_angle, euler, quaternion
from ._arrays import Array, as_array, unit
from .errors import DavenportAxesError, first_index

#: Largest |nᵢ · nᵢ₊₁| of consecutive normalised axes (scipy's from_davenport).
ORTHOGONALITY_TOLERANCE = 1e-7


def check_axes(axes: Any, name: str = "axes") -> Array:
    """Unit axes (..., 3, 3), one per row, of valid Davenport axes.

    Raises
    ------
    NonFiniteError, ShapeError
    ZeroNormError
        An axis has zero length.
    DavenportAxesError
        The first and second, or second and third, axes are not perpendicular.
    """
    a = as_array(axes, (3, 3), name)
    n = unit(a, name)
    for k in (0, 1):
        off = np.abs(np.sum(n[..., k, :] * n[..., k + 1, :], axis=-1)) > ORTHOGONALITY_TOLERANCE
        if off.any():
            index = first_index(off)
            raise DavenportAxesError(
                f"{name} {k} and {k + 1} must be perpendicular: after normalising, their dot "
                f"product is {float(np.sum(n[index][k] * n[index][k + 1])):.3g}, more than "
                f"{ORTHOGONALITY_TOLERANCE:g}",
                field=name,
                index=index,
            )
    return n


def to_quaternion(axes: Any, angles: Any, frame: euler.Frame) -> Array:
    """Unit quaternions of Davenport angles (radians).

    Parameters
    ----------
    axes : array_like, shape (..., 3, 3)
        The three axes, one per row, any non-zero lengths (see :func:`check_axes`).
    angles : array_like, shape (..., 3)
        In axis order; broadcasts with the batch axes of ``axes``.
    frame : {"extrinsic", "intrinsic"}
    """
    n = check_axes(axes)
    a = as_array(angles, (3,), "angles")
    turns = [axis_angle.to_quaternion(n[..., k, :], a[..., k]) for k in range(3)]
    if frame == "extrinsic":
        return quaternion.multiply(turns[2], quaternion.multiply(turns[1], turns[0]))
    return quaternion.multiply(turns[0], quaternion.multiply(turns[1], turns[2]))


def from_quaternion(q: Array, axes: Any, frame: euler.Frame) -> tuple[Array, NDArray[np.bool_]]:
    """Davenport angles about ``axes`` of unit quaternions, with a gimbal-lock flag.

    Parameters
    ----------
    q : ndarray, shape (..., 4)
    axes : array_like, shape (3, 3) or (..., 3, 3)
        One axis per row, broadcasting with the batch of ``q``.
    frame : {"extrinsic", "intrinsic"}

    Returns
    -------
    angles : ndarray, shape (..., 3)
        In axis order, each in [−π, π).
    gimbal_lock : ndarray of bool, shape (...)
    """
    n = check_axes(axes)
    extrinsic = frame == "extrinsic"
    n1, n2, n3 = n[..., 0, :], n[..., 1, :], n[..., 2, :]
    if not extrinsic:  # intrinsic abc is extrinsic cba with the angles reversed
        n1, n3 = n3, n1
    cross = np.cross(n1, n2)
    sin_lam = np.sum(n3 * cross, axis=-1)
    # n₃ = ±n₁ (λ = 0 or π, e.g. z-x-z): rounding would pick the sign of λ, and with it which
    # of the two angle sets is reported (scipy's does); exact inputs give sin λ = 0 anyway.
    sin_lam = np.where(np.abs(sin_lam) <= 1e-12, 0.0, sin_lam)
    lam = np.arctan2(sin_lam, np.sum(n3 * n1, axis=-1))
    # λ in [0, π]: with n₂ reversed (and the middle angle negated at the end), as scipy does
    flip = lam < 0
    n2 = np.where(flip[..., None], -n2, n2)
    cross = np.where(flip[..., None], -cross, cross)
    lam = np.abs(lam)
    # rotate by λ about n₂, which takes n₃ onto n₁: the sequence becomes symmetric
    half = 0.5 * lam
    turn = np.concatenate([np.cos(half)[..., None], np.sin(half)[..., None] * n2], axis=-1)
    t = quaternion.multiply(turn, q)
    v = t[..., 1:]
    a, b = t[..., 0], np.sum(v * n1, axis=-1)
    c, d = np.sum(v * n2, axis=-1), np.sum(v * cross, axis=-1)
    angles, locked = euler.symmetric_angles(a, b, c, d, extrinsic)
    angles[1] = angles[1] - lam
    out: Array = (np.stack(angles, axis=-1) + np.pi) % (2.0 * np.pi) - np.pi
    out[..., 1] = np.where(flip, -out[..., 1], out[..., 1])
    return out, locked
