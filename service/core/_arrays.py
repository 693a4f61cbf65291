"""Edge validation shared by the core modules: float64 arrays, shapes, finiteness, safe norms."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import NonFiniteError, ShapeError, ZeroNormError, first_index

Array = NDArray[np.float64]

# Below this length a quaternion or axis has no direction: every component is zero or subnormal.
TINY = float(np.finfo(np.float64).tiny)


def as_array(x: Any, trailing: tuple[int, ...], name: str) -> Array:
    """Return ``x`` as a float64 array whose last axes are ``trailing``; reject non-finite values.

    Leading axes (any number, possibly none) are the batch. Raises :class:`ShapeError` or
    :class:`NonFiniteError` naming ``name``.
    """
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"{name} is not a numeric array", field=name) from exc
    n = len(trailing)
    if a.ndim < n or a.shape[a.ndim - n :] != trailing:
        want = "(..., " + ", ".join(map(str, trailing)) + ")" if n else "a scalar batch"
        raise ShapeError(f"{name} must have shape {want}, got {a.shape}", field=name)
    finite: NDArray[np.bool_] = np.isfinite(a)
    if n:
        finite = np.all(finite, axis=tuple(range(-n, 0)))
    if not finite.all():
        index = first_index(~finite)
        raise NonFiniteError(f"{name} has a non-finite value", field=name, index=index)
    return a


def safe_norm(v: Array) -> Array:
    """Euclidean norm over the last axis that neither overflows nor underflows.

    ``sqrt(sum(v**2))`` overflows for components near 1e155 and underflows to 0 below 1e-155;
    scaling by the largest magnitude first keeps every finite vector's norm finite and exact to
    rounding.
    """
    scale = np.max(np.abs(v), axis=-1)
    safe = np.where(scale > 0, scale, 1.0)
    with np.errstate(over="ignore"):  # a norm beyond float64 is inf; callers check for it
        result: Array = scale * np.sqrt(np.sum((v / safe[..., None]) ** 2, axis=-1))
    return result


def unit(v: Array, name: str) -> Array:
    """Normalise vectors over the last axis; a vector whose components are all below TINY
    (zero or subnormal) has no direction and raises :class:`ZeroNormError`."""
    scale = np.max(np.abs(v), axis=-1)
    zero = scale < TINY
    if zero.any():
        index = first_index(zero)
        raise ZeroNormError(
            f"{name} has zero length (every component is zero or subnormal)",
            field=name,
            index=index,
        )
    w = v / scale[..., None]
    result: Array = w / np.sqrt(np.sum(w * w, axis=-1))[..., None]
    return result


def tree_product(items: Array, multiply: Callable[[Array, Array], Array], axis: int) -> Array:
    """The product xₙ ⋯ x₂ x₁ of the items along ``axis`` (the first item rightmost, i.e. applied
    first), by pairwise tree reduction: log2(n) vectorised products instead of a loop over items.

    ``axis`` counts from the end (-2 for quaternions (..., n, 4), -3 for matrices (..., n, k, k));
    ``multiply`` must broadcast over leading axes. n >= 1.
    """
    x = np.moveaxis(items, axis, 0)
    while len(x) > 1:
        even = len(x) - len(x) % 2
        x = np.concatenate([multiply(x[1:even:2], x[0:even:2]), x[even:]])
    result: Array = x[0]
    return result
