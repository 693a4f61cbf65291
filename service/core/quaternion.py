"""Quaternions (w, x, y, z), scalar first: the hub every other representation converts through.

Conventions (docs/conventions.md §4): q = w + ix + jy + kz with Hamilton's rules (ij = k); a unit
quaternion rotates a vector v as (0; v') = q (0; v) q̄; "first p, then q" is the product q p; q and
-q are the same rotation. Every function takes arrays whose last axis has length 4 and any number
of leading batch axes, which broadcast like NumPy operands.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from . import single
from ._arrays import (
    BLOCK,
    Array,
    as_array,
    blockwise,
    components,
    safe_norm,
    tree_product,
    unit,
)

Frame = Literal["world", "body"]


def normalize(q: Any) -> Array:
    """Validate and scale quaternions to unit length.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        (w, x, y, z), any non-zero finite length.

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions (the sign is kept; see :func:`canonical`).

    Raises
    ------
    NonFiniteError, ShapeError, ZeroNormError
        For non-finite components, a wrong shape, or components that are all zero or subnormal.
    """
    return unit(as_array(q, (4,), "quaternion"), "quaternion")


def norm(q: Array) -> Array:
    """|q| = sqrt(w² + x² + y² + z²) over the last axis, without overflow or underflow."""
    return safe_norm(q)


@blockwise(1, 1)
def multiply(p: Array, q: Array) -> Array:
    """Hamilton product p q: (pw qw − pv·qv; pw qv + qw pv + pv × qv). Shapes (..., 4)."""
    pw, px, py, pz = components(p)
    qw, qx, qy, qz = components(q)
    return np.stack(
        [
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy + py * qw + pz * qx - px * qz,
            pw * qz + pz * qw + px * qy - py * qx,
        ],
        axis=-1,
    )


def conjugate(q: Array) -> Array:
    """q̄ = (w; −x, −y, −z)."""
    result: Array = q * np.array([1.0, -1.0, -1.0, -1.0])
    return result


def inverse(q: Array) -> Array:
    """q⁻¹ = q̄ / |q|²; for unit quaternions this is the conjugate, the inverse rotation."""
    n = norm(q)
    return conjugate(q) / n[..., None] / n[..., None]


_LEAD_WEIGHTS = np.array([8.0, 4.0, 2.0, 1.0])


@blockwise(1)
def canonical(q: Array) -> Array:
    """Pick the sign of each quaternion so that w > 0, or w = 0 and the first non-zero of
    x, y, z is positive. q and −q are one rotation; this makes outputs unique."""
    # The sign of 8 sgn(w) + 4 sgn(x) + 2 sgn(y) + sgn(z) is that of the first non-zero component:
    # each weight exceeds the sum of those after it.
    flip = np.sign(q) @ _LEAD_WEIGHTS < 0
    return np.where(flip[..., None], -q, q)


def identity(shape: tuple[int, ...] = ()) -> Array:
    """Identity quaternions (1; 0 0 0) of batch shape ``shape``."""
    q = np.zeros((*shape, 4))
    q[..., 0] = 1.0
    return q


def apply(q: Array, points: Array) -> Array:
    """Rotate points by unit quaternions: v' = q v q̄.

    Parameters
    ----------
    q : ndarray, shape (4,) or (..., 4)
        Unit quaternions.
    points : ndarray, shape (..., 3)
        Points; a single quaternion rotates every point, otherwise the batch axes broadcast.

    Returns
    -------
    ndarray, shape (..., 3)
    """
    if q.ndim == 1:
        # One rotation for many points: v' = v R with the row matrix (built by the scalar path:
        # the batched kernel costs ~20 µs of call overhead for one quaternion).
        w, x, y, z = q.tolist()
        # C order: matmul with a transposed (Fortran-ordered) R runs 3x slower at 1e6 points
        R = np.ascontiguousarray(np.array(single.to_matrix((w, x, y, z))).T)
        if points.ndim != 2 or len(points) <= BLOCK:
            result: Array = points @ R
            return result
        # Large batches in cache-sized blocks written straight into the result: the product
        # then streams at memory speed (1e6 points: 1.9 ms, against 4.7 ms for one matmul and
        # 2.8 ms for scipy's Cython loop, measured side by side).
        out = np.empty(points.shape)
        for start in range(0, len(points), 4 * BLOCK):
            np.matmul(points[start : start + 4 * BLOCK], R, out=out[start : start + 4 * BLOCK])
        return out
    return _sandwich(q, points)


@blockwise(1, 1)
def _sandwich(q: Array, points: Array) -> Array:
    # t = 2 u × v; v' = v + w t + u × t  (the sandwich product without forming q v q̄)
    u = q[..., 1:]
    t = 2.0 * np.cross(u, points)
    result: Array = points + q[..., :1] * t + np.cross(u, t)
    return result


def compose(qs: Array, frame: Frame = "world") -> Array:
    """Compose rotations along axis −2, the first one applied first.

    Parameters
    ----------
    qs : ndarray, shape (..., n, 4)
        n >= 1 unit quaternions per batch item, in application order.
    frame : {"world", "body"}
        ``"world"``: each rotation turns about the fixed world axes, so the result is
        qₙ ⋯ q₂ q₁. ``"body"``: each rotation turns about the axes already moved by the previous
        ones (intrinsic), so the result is q₁ q₂ ⋯ qₙ.

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions (renormalised once at the end).
    """
    if qs.shape[-2] < 1:
        raise ValueError("compose needs at least one rotation")
    out = tree_product(qs if frame == "world" else qs[..., ::-1, :], multiply, -2)
    result: Array = out / norm(out)[..., None]
    return result


def relative(start: Array, end: Array, frame: Frame = "world") -> Array:
    """The rotation r that carries orientation ``start`` to ``end`` (unit quaternions).

    ``"world"``: r turns about the world axes after ``start`` (end = r start, r = end start̄);
    ``"body"``: r turns about start's own axes (end = start r, r = start̄ end).
    """
    if frame == "world":
        return multiply(end, conjugate(start))
    return multiply(conjugate(start), end)


def rotation_angle(q: Array) -> Array:
    """Angle in [0, π] of the rotation of unit quaternions: 2·atan2(|v|, |w|).

    Unlike 2·acos(|w|) this keeps full relative precision for tiny angles, and it ignores the
    sign of q.
    """
    result: Array = 2.0 * np.arctan2(safe_norm(q[..., 1:]), np.abs(q[..., 0]))
    return result


def angle_between(p: Array, q: Array) -> Array:
    """Geodesic angle in [0, π] between the rotations of unit quaternions p and q."""
    return rotation_angle(multiply(conjugate(p), q))
