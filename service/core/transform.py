"""Homogeneous 4x4 transforms (docs/conventions.md §6): scale, then rotate, then translate.

In row convention a point is the row (x y z 1) and (x' y' z' 1) = (x y z 1) M with M = MS MR MP:
the linear part is diag(s) R and the translation sits in the last row, m[3][0..2] (the DX
Library's MATRIX). In column convention M is the transpose: the linear part is R diag(s) and the
translation is the last column. The maths is written once, in column form;
:func:`matrix.to_column` / :func:`matrix.from_column` make the switch (they transpose the last two
axes, whatever their size).

A transform is affine when its last column (row convention; last row in column convention) is
(0, 0, 0, 1). Anything else is projective and is rejected by every function here: it has no
scale, rotation and translation, and it does not map points to points without a division.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from . import matrix
from ._arrays import Array, as_array, safe_norm, tree_product
from .errors import (
    NotAffineError,
    ReflectionError,
    ShapeError,
    ShearError,
    SingularMatrixError,
    first_index,
)

#: What :func:`to_parts` does with a reflection (det < 0): reject it, or put the minus sign on
#: the scale of the named axis (three.js's ``Matrix4.decompose`` negates x).
Reflection = Literal["error", "negate_x", "negate_y", "negate_z"]

# Smallest singular value of the linear part below this fraction of the largest: the transform
# flattens space to within float64 precision, so it has no inverse and no rotation.
_SINGULAR = 1e-12

_AFFINE_ROW = np.array([0.0, 0.0, 0.0, 1.0])


def from_parts(scale: Any, q: Array, translation: Any, *, vectors: matrix.Vectors) -> Array:
    """4x4 transforms M = MS MR MP: scale, then rotate, then translate.

    Parameters
    ----------
    scale : array_like, shape (..., 3)
        (sx, sy, sz) along the model's own axes; zero and negative factors are allowed.
    q : ndarray, shape (..., 4)
        Unit quaternions (w, x, y, z).
    translation : array_like, shape (..., 3)
    vectors : {"row", "column"}
        Convention of the result: translation in the last row (row) or last column (column).

    Returns
    -------
    ndarray, shape (..., 4, 4)
        The batch axes of the three inputs broadcast.
    """
    s = as_array(scale, (3,), "scale")
    t = as_array(translation, (3,), "translation")
    R = matrix.from_quaternion(q, vectors="column")
    shape = np.broadcast_shapes(s.shape[:-1], R.shape[:-2], t.shape[:-1])
    C = np.zeros((*shape, 4, 4))
    C[..., :3, :3] = R * s[..., None, :]  # R diag(s): scale first, then rotate
    C[..., :3, 3] = t
    C[..., 3, 3] = 1.0
    return matrix.from_column(C, vectors)


def check(
    M: Any,
    *,
    vectors: matrix.Vectors,
    tolerance: float = matrix.DEFAULT_TOLERANCE,
    name: str = "matrix",
) -> Array:
    """Validate affine 4x4 transforms; return them in column form with an exact (0, 0, 0, 1) row.

    The last column (row convention) or row (column convention) may differ from (0, 0, 0, 1) by
    at most ``tolerance`` per entry (float32 or printed data); it is then set exactly.

    Raises
    ------
    NonFiniteError, ShapeError
    NotAffineError
        A projective transform.
    """
    C = matrix.to_column(as_array(M, (4, 4), name), vectors)
    off = np.max(np.abs(C[..., 3, :] - _AFFINE_ROW), axis=-1) > tolerance
    if off.any():
        index = first_index(off)
        part = "last column" if vectors == "row" else "last row"
        found = ", ".join(f"{v:.6g}" for v in C[index][3])
        raise NotAffineError(
            f"{name} is not an affine transform: its {part} is ({found}), not (0, 0, 0, 1); a "
            f"projective matrix has no scale, rotation and translation",
            field=name,
            index=index,
        )
    C = C.copy()
    C[..., 3, :] = _AFFINE_ROW
    return C


def _check_invertible(A: Array, name: str) -> None:
    sv = np.linalg.svd(matrix.scaled(A)[0], compute_uv=False)
    ratio = sv[..., -1] / np.where(sv[..., 0] > 0, sv[..., 0], 1.0)
    singular = ratio <= _SINGULAR
    if singular.any():
        index = first_index(singular)
        raise SingularMatrixError(
            f"{name} is singular: its 3x3 part flattens space (smallest singular value "
            f"{float(ratio[index]):.3g} of the largest), so it has no inverse and no rotation",
            field=name,
            index=index,
        )


def to_parts(
    M: Any,
    *,
    vectors: matrix.Vectors,
    tolerance: float = matrix.DEFAULT_TOLERANCE,
    reflection: Reflection = "error",
    name: str = "matrix",
) -> tuple[Array, Array, Array]:
    """Split affine transforms into scale, rotation and translation (the inverse of
    :func:`from_parts`).

    The scale factors are the lengths of the linear part's axes (rows in row convention,
    columns in column convention), so they are positive unless there is a reflection. Policy,
    so that a wrong rotation is never returned:

    - shear (scaled axes not perpendicular within ``tolerance``, as max |RᵀR − I| of the
      normalised axes) is rejected: no scale and rotation reproduce it;
    - a singular linear part (a zero scale) is rejected: it has no rotation;
    - a reflection (det < 0) is rejected with ``reflection="error"`` (default), because which
      axis is mirrored is not determined by the matrix; ``"negate_x"`` (or y, z) makes that
      axis's scale negative and returns the proper rotation that goes with it.

    Returns
    -------
    scale : ndarray, shape (..., 3)
    q : ndarray, shape (..., 4)
        Unit quaternions (sign not canonicalised).
    translation : ndarray, shape (..., 3)

    Raises
    ------
    NotAffineError, SingularMatrixError, ReflectionError, ShearError
    """
    C = check(M, vectors=vectors, tolerance=tolerance, name=name)
    A, t = C[..., :3, :3], C[..., :3, 3]
    _check_invertible(A, name)
    s = safe_norm(np.swapaxes(A, -1, -2))  # column lengths of R diag(s)
    R = A / s[..., None, :]
    negative = np.linalg.det(R) < 0
    if negative.any():
        if reflection == "error":
            raise ReflectionError(
                f"{name} contains a reflection (determinant < 0): which axis is mirrored is "
                f'not determined; send "reflection": "negate_x" (or _y, _z) to put the minus '
                f"sign on that scale factor",
                field=name,
                index=first_index(negative),
            )
        flip = np.where(np.arange(3) == "xyz".index(reflection[-1]), -1.0, 1.0)
        sign = np.where(negative[..., None], flip, 1.0)
        s, R = s * sign, R * sign[..., None, :]
    err = matrix.orthogonality_error(R)
    if (err > tolerance).any():
        index = first_index(err > tolerance)
        raise ShearError(
            f"{name} has shear: its scaled axes are not perpendicular (max |RᵀR − I| = "
            f"{float(err[index]):.3g} after normalising them, tolerance {tolerance:g}), so no "
            f"scale, rotation and translation reproduce it",
            field=name,
            index=index,
        )
    return s, matrix.to_quaternion(R, vectors="column"), t


def apply(
    M: Any,
    points: Any,
    *,
    vectors: matrix.Vectors,
    tolerance: float = matrix.DEFAULT_TOLERANCE,
) -> Array:
    """Transform points: (x' y' z' 1) = (x y z 1) M in row convention (M (x y z 1)ᵀ in column).

    Parameters
    ----------
    M : array_like, shape (4, 4) or (..., 4, 4)
        Affine transforms; one transform acts on every point, otherwise the batch axes broadcast.
    points : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3)
    """
    C = check(M, vectors=vectors, tolerance=tolerance)
    p = as_array(points, (3,), "points")
    A, t = C[..., :3, :3], C[..., :3, 3]
    if C.ndim == 2:
        result: Array = p @ A.T + t
        return result
    batched: Array = (A @ p[..., None])[..., 0] + t
    return batched


def inverse(
    M: Any, *, vectors: matrix.Vectors, tolerance: float = matrix.DEFAULT_TOLERANCE
) -> Array:
    """Inverse affine transforms: [A t; 0 1]⁻¹ = [A⁻¹ −A⁻¹t; 0 1] in column form.

    Raises
    ------
    NotAffineError, SingularMatrixError
    """
    C = check(M, vectors=vectors, tolerance=tolerance)
    A, t = C[..., :3, :3], C[..., :3, 3]
    _check_invertible(A, "matrix")
    An, c = matrix.scaled(A)
    Ai = np.linalg.inv(An) / c[..., None, None]
    out = np.zeros_like(C)
    out[..., :3, :3] = Ai
    out[..., :3, 3] = -(Ai @ t[..., None])[..., 0]
    out[..., 3, 3] = 1.0
    return matrix.from_column(out, vectors)


def chain(
    Ms: Any, *, vectors: matrix.Vectors, tolerance: float = matrix.DEFAULT_TOLERANCE
) -> Array:
    """The single transform equal to applying ``Ms[..., 0, :, :]`` first, then the next, ...

    In row convention that is M₁ M₂ ⋯ Mₙ, in column convention Mₙ ⋯ M₂ M₁.

    Parameters
    ----------
    Ms : array_like, shape (..., n, 4, 4)
        n >= 1 affine transforms per batch item, in application order.
    """
    C = check(Ms, vectors=vectors, tolerance=tolerance, name="matrices")
    if C.ndim < 3 or C.shape[-3] < 1:
        raise ShapeError("chain needs at least one transform", field="matrices")
    return matrix.from_column(tree_product(C, np.matmul, -3), vectors)
