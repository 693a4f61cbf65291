"""Edge validation shared by the core modules: float64 arrays, shapes, finiteness, safe norms."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numpy as np
from numpy.typing import NDArray

from .errors import NonFiniteError, ShapeError, ZeroNormError, first_index

Array = NDArray[np.float64]

# Below this length a quaternion or axis has no direction: every component is zero or subnormal.
TINY = float(np.finfo(np.float64).tiny)


def all_finite(a: Array) -> bool:
    """Whether every value of ``a`` is finite. The sum of the squares is NaN or infinite when
    a value is; only when finite values overflow it (magnitudes past ~1e154) are they looked at
    one by one. ``np.vdot`` because it raises no floating-point warnings (``np.dot`` and sums
    do, and warnings are errors under the tests), on the values in memory order (a view for C-
    and Fortran-ordered arrays, where vdot's own flattening copies the latter). For 1,000 points
    half the time of ``np.isfinite(a).all()``, with no temporary mask."""
    flat = np.ravel(a, order="K")
    return math.isfinite(np.vdot(flat, flat)) or bool(np.isfinite(a).all())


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
    if all_finite(a):
        return a
    finite: NDArray[np.bool_] = np.isfinite(a)
    if n:
        finite = np.all(finite, axis=tuple(range(-n, 0)))
    if not finite.all():
        index = first_index(~finite)
        raise NonFiniteError(f"{name} has a non-finite value", field=name, index=index)
    return a


#: Items per block in :func:`blockwise`: the temporaries of a kernel (tens of arrays of this
#: many float64) then fit in a core's L2 cache. Measured at 1e6 items on this kind of machine:
#: 4096-8192 is the sweet spot (matrix from quaternion 205 -> 58 ms, Hamilton product 100 -> 33).
BLOCK = 8192

F = TypeVar("F", bound=Callable[..., Any])


def blockwise(*core_ndims: int) -> Callable[[F], F]:
    """Evaluate a batched kernel block by block over its (broadcast) batch.

    A NumPy kernel of a few dozen element-wise operations streams each temporary through main
    memory when the batch is large; in blocks of :data:`BLOCK` items they stay in cache, and the
    interleaved writes of (..., 3, 3) or (..., 4) results stop thrashing it. ``core_ndims[i]``
    is the number of trailing non-batch axes of the i-th positional argument; further arguments
    and keywords are passed through. Results (an array or a tuple of arrays) have the batch as
    their leading axes. Small batches call the kernel directly.
    """

    def decorate(kernel: F) -> F:
        @functools.wraps(kernel)
        def run(*args: Any, **kwargs: Any) -> Any:
            k = len(core_ndims)
            if all(np.size(a) <= BLOCK * 4 for a in args[:k]):
                return kernel(*args, **kwargs)
            arrays = [np.asarray(a) for a in args[:k]]
            cores = [a.shape[a.ndim - c :] for a, c in zip(arrays, core_ndims, strict=True)]
            pairs = list(zip(arrays, cores, strict=True))
            batch = np.broadcast_shapes(*(a.shape[: a.ndim - len(c)] for a, c in pairs))
            size = math.prod(batch)
            if size == 0:  # large inputs that broadcast to nothing (e.g. 1e4 rotations x 0 points)
                return kernel(*args, **kwargs)
            flat = [np.broadcast_to(a, batch + c).reshape(size, *c) for a, c in pairs]
            outputs: list[Array] = []
            single = True
            for start in range(0, size, BLOCK):
                part = kernel(*(f[start : start + BLOCK] for f in flat), *args[k:], **kwargs)
                single = not isinstance(part, tuple)
                parts = (part,) if single else part
                if not outputs:
                    outputs = [np.empty((size, *p.shape[1:]), p.dtype) for p in parts]
                for out, p in zip(outputs, parts, strict=True):
                    out[start : start + BLOCK] = p
            shaped = [out.reshape(*batch, *out.shape[1:]) for out in outputs]
            return shaped[0] if single else tuple(shaped)

        return cast(F, run)

    return decorate


def components(a: Array) -> Array:
    """``a`` with its last axis moved first and made contiguous, for component-wise arithmetic.

    In a (..., 4) array the components of one item are interleaved, so arithmetic on one of
    them streams every cache line of the whole array; contiguous planes cut the memory traffic
    by the number of components (measured at 1e6 quaternions: 5.3 ms -> 1.4 ms per add). Tiny
    arrays (single requests) are left as views: there the copy would cost more than it saves.
    """
    moved = a.transpose((a.ndim - 1, *range(a.ndim - 1)))  # np.moveaxis, without its checks
    return np.ascontiguousarray(moved) if moved.size > 256 else moved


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
