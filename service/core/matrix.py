"""3x3 rotation matrices in row (v' = v M) or column (v' = M v) convention.

The two matrices of one rotation are transposes of each other (docs/conventions.md §2). Every
function here takes the convention as a required keyword, ``vectors="row"`` or
``vectors="column"``, so no caller can leave it to guesswork; internally the maths is written
once, in column form.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from ._arrays import Array, as_array, blockwise, components
from .errors import (
    ImproperRotationError,
    NotOrthogonalError,
    SingularMatrixError,
    first_index,
)

Vectors = Literal["row", "column"]

#: Largest accepted max |RᵀR − I| for an input rotation matrix (and |det R − 1| follows).
#: Looser than float64 rounding so that matrices printed with 7 significant digits, or computed
#: in float32, are accepted; anything further off must ask for ``orthonormalize``.
DEFAULT_TOLERANCE = 1e-6

# |det M| below this fraction of (max |entry|)³ means M flattens space: no rotation is near it.
# (A rotation scaled to largest entry 1 has |det| >= 1/(√3)³ ≈ 0.19, so this is far from any.)
_SINGULAR = 1e-9


def to_column(R: Array, vectors: Vectors) -> Array:
    """Matrices written in ``vectors`` convention, rewritten in column convention.

    This and :func:`from_column` are the one place where the row/column switch is made: a row
    matrix is the transpose of the column matrix of the same rotation.
    """
    if vectors == "row":
        return np.swapaxes(R, -1, -2)
    if vectors == "column":
        return R
    raise ValueError(f"vectors must be 'row' or 'column', not {vectors!r}")


def from_column(R: Array, vectors: Vectors) -> Array:
    """Column-convention matrices rewritten in ``vectors`` convention."""
    return to_column(R, vectors)  # the transpose is its own inverse


@blockwise(1)
def from_quaternion(q: Array, *, vectors: Vectors) -> Array:
    """Rotation matrices of unit quaternions (w, x, y, z).

    Parameters
    ----------
    q : ndarray, shape (..., 4)
        Unit quaternions.
    vectors : {"row", "column"}
        Convention of the returned matrices.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    w, x, y, z = components(q)
    ww, xx, yy, zz = w * w, x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    # Diagonals as w² + x² − y² − z² (scipy's form), not 1 − 2(y² + z²): on a normalised
    # quaternion whose components are equal in pairs (axis-aligned quarter turns) the squares
    # cancel exactly, where 1 − 2(y² + z²) leaves the rounding of |q|² ≠ 1 (2.2e-16 for 90°).
    flat = np.stack(
        [
            *(ww + xx - yy - zz, 2 * (xy - wz), 2 * (xz + wy)),
            *(2 * (xy + wz), ww - xx + yy - zz, 2 * (yz - wx)),
            *(2 * (xz - wy), 2 * (yz + wx), ww - xx - yy + zz),
        ],
        axis=-1,
    )
    return from_column(flat.reshape(*flat.shape[:-1], 3, 3), vectors)


@blockwise(2)
def to_quaternion(R: Array, *, vectors: Vectors) -> Array:
    """Unit quaternions of proper rotation matrices (not re-validated; see :func:`check`).

    Uses the branch on the largest of (R00, R11, R22, trace) so that the divisor is never small
    (Shepperd 1978; Markley, "Unit quaternion from rotation matrix", JGCD 31(2), 2008), as scipy
    does. The sign is not canonicalised.

    Parameters
    ----------
    R : ndarray, shape (..., 3, 3)
    vectors : {"row", "column"}
        Convention of ``R``.

    Returns
    -------
    ndarray, shape (..., 4)
    """
    M = to_column(R, vectors)
    m00, m11, m22 = M[..., 0, 0], M[..., 1, 1], M[..., 2, 2]
    trace = m00 + m11 + m22
    choice = np.argmax(np.stack([m00, m11, m22, trace], axis=-1), axis=-1)
    s01, s02, s12 = (
        M[..., 0, 1] + M[..., 1, 0],
        M[..., 0, 2] + M[..., 2, 0],
        M[..., 1, 2] + M[..., 2, 1],
    )
    d10, d02, d21 = (
        M[..., 1, 0] - M[..., 0, 1],
        M[..., 0, 2] - M[..., 2, 0],
        M[..., 2, 1] - M[..., 1, 2],
    )
    candidates = np.stack(
        [
            np.stack([d21, 1 - trace + 2 * m00, s01, s02], axis=-1),  # x largest
            np.stack([d02, s01, 1 - trace + 2 * m11, s12], axis=-1),  # y largest
            np.stack([d10, s02, s12, 1 - trace + 2 * m22], axis=-1),  # z largest
            np.stack([1 + trace, d21, d02, d10], axis=-1),  # w largest
        ],
        axis=-2,
    )
    q = np.take_along_axis(candidates, choice[..., None, None], axis=-2)[..., 0, :]
    result: Array = q / np.sqrt(np.sum(q * q, axis=-1))[..., None]
    return result


def scaled(M: Array) -> tuple[Array, Array]:
    """(M / c, c) with c = max |entry| per matrix (1 for a zero matrix): entries near 1e308 or
    1e-308 would overflow or lose precision in a determinant, an SVD or an inverse."""
    c = np.max(np.abs(M), axis=(-2, -1))
    c = np.where(c > 0, c, 1.0)
    return M / c[..., None, None], c


def orthogonality_error(R: Array) -> Array:
    """max |RᵀR − I| per matrix (the same for either convention)."""
    gram = np.swapaxes(R, -1, -2) @ R
    err: Array = np.max(np.abs(gram - np.eye(3)), axis=(-2, -1))
    return err


def nearest_rotation(M: Array) -> Array:
    """The proper rotation closest to M in the Frobenius norm: U diag(1, 1, det(U Vᵀ)) Vᵀ from the
    SVD M = U S Vᵀ (the orthogonal Procrustes solution; Higham 1989). Convention-independent."""
    U, _, Vt = np.linalg.svd(M)
    d = np.sign(np.linalg.det(U @ Vt))
    U = U.copy()
    U[..., :, 2] *= d[..., None]
    result: Array = U @ Vt
    return result


def check(
    R: Any,
    *,
    tolerance: float = DEFAULT_TOLERANCE,
    orthonormalize: bool = False,
    name: str = "matrix",
) -> Array:
    """Validate 3x3 rotation matrices (either convention: the checks are transpose-invariant).

    A matrix passes when it is finite, max |RᵀR − I| <= ``tolerance`` and det R > 0. With
    ``orthonormalize=True`` a matrix further off is replaced by its nearest proper rotation,
    but only if it is non-singular with positive determinant: a reflection or a flattening
    matrix is never silently turned into a rotation.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        The matrices (nearest rotations where orthonormalised).

    Raises
    ------
    NonFiniteError, ShapeError
        Non-finite entries or a wrong shape.
    SingularMatrixError
        |det R| is negligible against the size of the entries.
    ImproperRotationError
        det R < 0 (a reflection, e.g. a left/right-handed mix-up).
    NotOrthogonalError
        Off by more than ``tolerance`` and ``orthonormalize`` is false.
    """
    M = as_array(R, (3, 3), name)
    det = np.linalg.det(scaled(M)[0])  # on the scaled matrix: no overflow, no underflow
    err = orthogonality_error(M)
    singular = np.abs(det) <= _SINGULAR
    if singular.any():
        index = first_index(singular)
        raise SingularMatrixError(
            f"{name} is singular: its determinant is negligible against its entries, so it "
            f"flattens space and no rotation is near it",
            field=name,
            index=index,
        )
    if (det < 0).any():
        index = first_index(det < 0)
        raise ImproperRotationError(
            f"{name} has a negative determinant: it is a reflection, not a rotation "
            f"(mixed-up handedness?)",
            field=name,
            index=index,
        )
    off = err > tolerance
    if off.any():
        if not orthonormalize:
            index = first_index(off)
            raise NotOrthogonalError(
                f"{name} is not orthonormal: max |RᵀR − I| = {float(err[index]):.3g} exceeds "
                f'the tolerance {tolerance:g}; send "orthonormalize": true for the nearest '
                f"rotation",
                field=name,
                index=index,
            )
        M = np.where(off[..., None, None], nearest_rotation(M), M)
    return M
