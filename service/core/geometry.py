"""Rotations fitted to data: aligning vector pairs, the mean of rotations, random rotations.

- :func:`align`: the rotation R minimising Σ wᵢ |tᵢ − R sᵢ|² (Wahba's problem), by the SVD of
  B = Σ wᵢ tᵢ sᵢᵀ (Kabsch; Markley, "Attitude determination using vector observations and the
  singular value decomposition", J. Astronaut. Sci. 36(3), 1988), with scipy's
  ``Rotation.align_vectors(target, source, weights, return_sensitivity=True)`` conventions:
  the root sum of squared distances and the sensitivity matrix.
- :func:`mean`: the chordal L2 mean, the rotation minimising Σ wᵢ ‖R − Rᵢ‖²_F: the eigenvector
  of Σ wᵢ qᵢ qᵢᵀ with the largest eigenvalue (Markley, Cheng, Crassidis & Oshman, "Averaging
  quaternions", JGCD 30(4), 2007), as scipy's ``Rotation.mean``.
- :func:`random`: uniform on SO(3): normalised 4-D Gaussian samples (Shoemake, "Uniform random
  rotations", Graphics Gems III, 1992), drawn exactly as scipy's ``Rotation.random``.

Vectors and rotations are in column form (t = R s); a quaternion (w, x, y, z) does the same.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import matrix
from ._arrays import TINY, Array, as_array, safe_norm
from .errors import (
    InvalidWeightsError,
    LengthMismatchError,
    NonFiniteError,
    NotUniqueError,
    ZeroNormError,
    first_index,
)

#: Vector pairs whose second and third singular values of B sum to at most this fraction of the
#: first are all parallel (within rounding): the turn about their direction is not determined.
#: scipy warns below 1e-16, which exactly parallel vectors off the coordinate axes miss (their
#: rounding leaves ~1e-16).
ALIGN_DEGENERATE = 1e-12
#: A mean whose two largest eigenvalues are within this fraction of the largest is not unique.
MEAN_DEGENERATE = 1e-12


def _weights(weights: Any, n: int, name: str = "weights") -> Array:
    """Non-negative weights (n,), not all zero; ones when ``weights`` is None."""
    if weights is None:
        return np.ones(n)
    w = as_array(weights, (), name).reshape(-1)
    if len(w) != n:
        raise LengthMismatchError(
            f"{len(w)} {name} for {n} items: give one weight per item", field=name
        )
    if (w < 0).any():
        index = first_index(w < 0)
        raise InvalidWeightsError(f"{name} must not be negative", field=name, index=index)
    if not (w > 0).any():
        raise InvalidWeightsError(f"{name} must not all be zero", field=name)
    return w


def align(source: Any, target: Any, weights: Any = None) -> tuple[Array, float, Array | None]:
    """The rotation that best turns ``source`` vectors onto ``target`` vectors.

    Parameters
    ----------
    source, target : array_like, shape (n, 3)
        Vector pairs, n >= 1, none of zero length. Their lengths act as weights too (as in
        scipy): normalise them first to weigh directions only.
    weights : array_like, shape (n,), optional
        Non-negative, not all zero (default: ones).

    Returns
    -------
    q : ndarray, shape (4,)
        Unit quaternion of R (target ≈ R source).
    rssd : float
        sqrt(Σ wᵢ |tᵢ − R sᵢ|²), in the vectors' unit.
    sensitivity : ndarray, shape (3, 3), or None
        For n >= 2: scipy's sensitivity matrix, mean(w)/ζ (κ I + B Bᵀ) with the singular
        values σ of B, ζ = (σ₁+σ₂)(σ₂+σ₃)(σ₃+σ₁) and κ = σ₁σ₂ + σ₂σ₃ + σ₃σ₁: proportional to
        the covariance of the error of R as a rotation vector in the target frame (radians²
        per unit of measurement variance). None for one pair, which has no such meaning.

    Raises
    ------
    LengthMismatchError, InvalidWeightsError, ZeroNormError, NonFiniteError
    NotUniqueError
        Two or more pairs, all parallel (or weighted so that only parallel ones count): the
        turn about their common direction is not determined (scipy warns and picks one).
    """
    s = as_array(source, (3,), "source").reshape(-1, 3)
    t = as_array(target, (3,), "target").reshape(-1, 3)
    if len(s) != len(t):
        raise LengthMismatchError(
            f"{len(t)} target vectors for {len(s)} source vectors: give them in pairs",
            field="target",
        )
    if len(s) == 0:
        raise LengthMismatchError("at least one vector pair is needed", field="source")
    # Large batches are memory-bound: every pass below avoids (n, 3) temporaries it can.
    scale = max(float(s.max()), float(-s.min()), float(t.max()), float(-t.min()))
    if not 1e-100 < scale < 1e100:  # so that |v|² neither overflows nor underflows below
        s, t = s / scale, t / scale
    else:
        scale = 1.0
    for name, v in (("source", s), ("target", t)):
        # the rule of _arrays.unit (every component below TINY), checked where |v|² is tiny
        suspect = np.flatnonzero(np.einsum("ij,ij->i", v, v) < 1e-200)
        zero = suspect[np.max(np.abs(v[suspect]), axis=1) < TINY / scale]
        if len(zero):
            raise ZeroNormError(f"{name} has a vector of zero length", field=name,
                                index=(int(zero[0]),))  # fmt: skip
    w = _weights(weights, len(s))
    if len(s) == 1:
        q = _shortest_arc(s[0], t[0])
        R = matrix.from_quaternion(q, vectors="column")
        rssd = scale * float(np.sqrt(w[0] * np.sum((t[0] - R @ s[0]) ** 2)))
        return q, rssd, None
    B = (t.T if weights is None else t.T * w) @ s  # Σ wᵢ tᵢ sᵢᵀ
    U, sigma, Vt = np.linalg.svd(B)
    if not sigma[1] + sigma[2] > ALIGN_DEGENERATE * sigma[0]:
        raise NotUniqueError(
            "the weighted vector pairs are all parallel: the turn about their common direction "
            "is not determined; send one pair for the shortest turn, or a pair that is not "
            "parallel to the others",
            field="source",
        )
    if np.linalg.det(U @ Vt) < 0:  # the nearest proper rotation (Kabsch)
        U[:, 2] = -U[:, 2]
        sigma[2] = -sigma[2]
    C = U @ Vt
    # From the residuals, not as scipy from Σ w(|t|² + |s|²) − 2 Σ σ: that difference cancels
    # (a fit to 1e-3 of vectors of length 10 keeps 9 of the 16 digits).
    residual = t - s @ C.T
    ssd = np.einsum("ij,ij->", residual, residual) if weights is None else np.einsum(
        "i,ij,ij->", w, residual, residual)  # fmt: skip
    rssd = scale * float(np.sqrt(ssd))
    zeta = (sigma[0] + sigma[1]) * (sigma[1] + sigma[2]) * (sigma[2] + sigma[0])
    kappa = sigma[0] * sigma[1] + sigma[1] * sigma[2] + sigma[2] * sigma[0]
    # mean(w)/ζ (κ I + B Bᵀ) is homogeneous of degree -2 in the vectors' scale (divided twice:
    # scale² is out of float64's range at either end)
    with np.errstate(over="ignore", under="ignore"):
        sensitivity = np.mean(w) / zeta * (kappa * np.eye(3) + B @ B.T) / scale / scale
    if not np.isfinite(sensitivity).all():
        raise NonFiniteError(
            f"the sensitivity of vectors this short (largest component {scale:.3g}) overflows "
            "float64: it grows as 1/length²; scale the vectors up (the rotation does not "
            "depend on their scale)",
            field="source",
        )
    return matrix.to_quaternion(C, vectors="column"), rssd, sensitivity


def _shortest_arc(s: Array, t: Array) -> Array:
    """The smallest rotation turning direction s onto direction t; for opposite directions a
    half turn about t's axis chosen as scipy does (e_k × t, k the smallest component of t)."""
    a, b = s / safe_norm(s), t / safe_norm(t)
    cross = np.cross(a, b)
    sine = safe_norm(cross)
    angle = np.arctan2(sine, np.dot(a, b))
    if sine > 0:
        axis = cross / sine
    elif np.dot(a, b) > 0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    else:
        axis = np.cross(np.eye(3)[int(np.argmin(np.abs(b)))], b)
        axis = axis / safe_norm(axis)
    return np.concatenate([[np.cos(0.5 * angle)], np.sin(0.5 * angle) * axis])


def mean(q: Array, weights: Any = None) -> Array:
    """The weighted chordal L2 mean of unit quaternions (n, 4): a unit quaternion (4,).

    It minimises Σ wᵢ ‖R − Rᵢ‖²_F over rotations R; q and −q count as the same rotation.

    Raises
    ------
    LengthMismatchError, InvalidWeightsError
    NotUniqueError
        Two or more rotations are equally good means (e.g. the identity and a half turn with
        equal weights: every turn about that axis in between is one).
    """
    w = _weights(weights, len(q))
    K = (w[:, None] * q).T @ q / np.sum(w)
    values, vectors = np.linalg.eigh(K)
    if values[3] - values[2] <= MEAN_DEGENERATE * values[3]:
        raise NotUniqueError(
            "the mean is not unique: the weighted rotations are balanced between two or more "
            "equally good means",
            field="rotations",
        )
    result: Array = vectors[:, 3]
    return result


def random(count: int, seed: int | None = None) -> Array:
    """``count`` rotations drawn uniformly from SO(3), as unit quaternions (count, 4).

    With a ``seed``, the rows of ``numpy.random.default_rng(seed).normal(size=(count, 4))``
    read as (x, y, z, w) and normalised: the quaternions of scipy's
    ``Rotation.random(count, rng=numpy.random.default_rng(seed))``, up to sign. Without one,
    fresh entropy from the operating system.
    """
    sample = np.random.default_rng(seed).normal(size=(count, 4))
    q = sample[:, [3, 0, 1, 2]]
    # Gaussian samples neither overflow nor underflow when squared: the plain norm is exact to
    # rounding. A row of four zeros has probability 0 (it would stand for the identity).
    n = np.sqrt(np.einsum("ij,ij->i", q, q))
    zero = n == 0
    if zero.any():
        q[zero], n[zero] = (1.0, 0.0, 0.0, 0.0), 1.0
    q /= n[:, None]
    return q
