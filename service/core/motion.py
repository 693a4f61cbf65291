"""Rotations applied step by step: the design document's programs (source code 1 and 2), its
motion samples (source code 3 and 4) and orientation driven by an angular velocity
(docs/conventions.md §§5, 7, 8 and 10).

A *program* is a list of steps; step s applies one rotation r_s (a rotation vector: axis times
angle) ``repeat_s`` times, recording the orientation after every single application. A step turns
either about the fixed world axes (the new turn comes after the orientation so far: P' = r P in
quaternions, ``M' = M R`` in row matrices, the document's ``M = M * RotAxis``) or about the body's
own axes as the previous turns left them (P' = P r).

Applying one rotation j times is one rotation by j times its angle about the same axis, so every
frame is computed in closed form (no error accumulates from frame to frame) and all frames at once:
the only sequential part, the orientation at the end of each step, is a prefix product evaluated
in log2(steps) vectorised passes. World-axis turns multiply on the left and body-axis turns on the
right, so however they are mixed, the orientation after step s is W_s P₀ B_s with W_s the product
of the world turns so far and B_s that of the body turns: two independent prefix products.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from . import axis_angle, matrix, quaternion
from ._arrays import Array, as_array, safe_norm, unit
from .errors import NonFiniteError

Method = Literal["quaternion", "matrix"]
Frame = quaternion.Frame

#: after(a, b): the rotation "b, then a about the world axes" (a b for quaternions).
After = Callable[[Array, Array], Array]


def _row_after(a: Array, b: Array) -> Array:
    """Row matrices: v' = v B A applies B first (docs/conventions.md §2)."""
    result: Array = b @ a
    return result


def _row_matrix(axis: Any, angle: Any) -> Array:
    return axis_angle.to_matrix(axis, angle, vectors="row")


def _select(mask: NDArray[np.bool_], a: Array, b: Array) -> Array:
    """a where mask else b; mask runs over the leading axis of (n, 4) or (n, 3, 3) arrays."""
    trailing = max(a.ndim, b.ndim) - mask.ndim
    return np.where(mask.reshape(mask.shape + (1,) * trailing), a, b)


def cumulative(x: Array, after: After, frame: Frame) -> Array:
    """Inclusive prefix compositions along axis 0, the first item applied first.

    ``frame="world"``: out[i] = x[i] after ... after x[0] (each turn about the fixed axes);
    ``"body"``: out[i] = x[0] then x[1] about the moved axes ... then x[i]. Computed by the
    Hillis–Steele scan (Hillis & Steele, "Data parallel algorithms", CACM 29(12), 1986): log2(n)
    vectorised passes instead of a loop over items; rounding grows with log2(n), not with n.

    Parameters
    ----------
    x : ndarray, shape (n, 4) or (n, 3, 3)
        Unit quaternions (with ``after=quaternion.multiply``) or rotation matrices.
    after : callable
        after(a, b) is "b first, then a about the world axes".
    """
    out = x.copy()
    d = 1
    while d < len(out):
        earlier, later = out[:-d], out[d:]
        out[d:] = after(later, earlier) if frame == "world" else after(earlier, later)
        d *= 2
    return out


def _axis_angle(rotvecs: Array) -> tuple[Array, Array]:
    """Unit axes and angles of rotation vectors; the zero vector gets the identity axis."""
    angle = safe_norm(rotvecs)
    safe = np.where(angle > 0, angle, 1.0)[..., None]
    axis = np.where(angle[..., None] > 0, rotvecs / safe, np.array(axis_angle.IDENTITY_AXIS))
    return axis, angle


def program(
    rotvecs: Any,
    repeats: Any,
    body: Any,
    *,
    start: Array | None = None,
    method: Method = "quaternion",
) -> Array:
    """Orientations before and after every single application of a program of repeated turns.

    Parameters
    ----------
    rotvecs : array_like, shape (s, 3)
        The turn of each step as a rotation vector (axis times angle, radians).
    repeats : array_like of int, shape (s,)
        How many times each step applies its turn (>= 0).
    body : array_like of bool, shape (s,)
        True where the step turns about the body's axes, False about the world axes.
    start : ndarray, shape (4,), optional
        Initial orientation (unit quaternion); default identity.
    method : {"quaternion", "matrix"}
        "quaternion": the document's source code 1, turns built as (cos θ/2; n sin θ/2)
        (``radtoqu``) and multiplied as quaternions; "matrix": source code 2, turns built by the
        arbitrary-axis formula (``radtomat``) and multiplied as row matrices.

    Returns
    -------
    ndarray, shape (1 + sum(repeats), 4) or (1 + sum(repeats), 3, 3)
        Frame 0 is ``start``; unit quaternions, or row-convention matrices (v' = v M) for
        ``method="matrix"``.
    """
    r = as_array(rotvecs, (3,), "rotvecs").reshape(-1, 3)
    k = np.asarray(repeats, dtype=np.int64).reshape(-1)
    in_body = np.asarray(body, dtype=bool).reshape(-1)
    q0 = quaternion.identity() if start is None else np.asarray(start, dtype=np.float64)
    axis, angle = _axis_angle(r)
    power: Callable[[Any, Any], Array]
    after: After
    if method == "quaternion":
        power, after, first = axis_angle.to_quaternion, quaternion.multiply, q0
    else:
        power, after, first = _row_matrix, _row_after, matrix.from_quaternion(q0, vectors="row")
    identity = power(axis_angle.IDENTITY_AXIS, 0.0)
    whole = power(axis, k * angle)  # each step's turns together
    world = cumulative(_select(in_body, identity, whole), after, "world")
    own = cumulative(_select(in_body, whole, identity), after, "body")
    ends = after(world, after(first, own))
    starts = np.concatenate([first[None], ends[:-1]])

    step = np.repeat(np.arange(len(k)), k)
    j = np.arange(len(step)) - np.repeat(np.cumsum(k) - k, k) + 1
    turn = power(axis[step], j * angle[step])
    before = starts[step]
    frames = _select(in_body[step], after(before, turn), after(turn, before))
    return np.concatenate([first[None], frames])


def trajectory(points: Any, rotvecs: Any, repeats: Any, body: Any, *, method: Method) -> Array:
    """The points after every single application of a program (see :func:`program`).

    The document's worked example (figure 1) is ``trajectory([[1, 0, 0]], [[0, 0, π/10],
    [0, π/10, 0]], [10, 10], [False, False], method=...)``.

    Parameters
    ----------
    points : array_like, shape (p, 3)
    method : {"quaternion", "matrix"}
        Rotate by q v q̄ (source code 1) or by v M with row matrices (source code 2); the frames
        agree to rounding.

    Returns
    -------
    ndarray, shape (1 + sum(repeats), p, 3)
        Frame 0 is the input points.
    """
    p = as_array(points, (3,), "points").reshape(-1, 3)
    R = program(rotvecs, repeats, body, method=method)
    if method == "quaternion":
        return quaternion.apply(R[:, None, :], p[None, :, :])
    result: Array = p @ R
    return result


def integrate(rotation: Array, omega: Any, steps: Any, dt: float, frame: Frame) -> Array:
    """Orientations under a piecewise-constant angular velocity, by the exact exponential map.

    One step of length dt under angular velocity ω is the rotation by angle |ω| dt about the
    axis ω/|ω| (the arbitrary-axis rotation of docs/conventions.md §5, the document's
    "rotation by an angular velocity vector"); k steps are one rotation by k |ω| dt, so the
    orientation is exact at every frame: no first-order (Euler) drift and no renormalisation.

    Parameters
    ----------
    rotation : ndarray, shape (4,)
        Initial orientation (unit quaternion).
    omega : array_like, shape (s, 3)
        Angular velocity of each segment, radians per unit time.
    steps : array_like of int, shape (s,)
        Steps of length ``dt`` in each segment.
    frame : {"world", "body"}
        Whether ω is expressed in world axes (q' = exp(ω dt) q) or body axes (q' = q exp(ω dt)).

    Returns
    -------
    ndarray, shape (1 + sum(steps), 4)
        Orientation at t = 0, dt, 2 dt, ...
    """
    w = as_array(omega, (3,), "omega").reshape(-1, 3)
    with np.errstate(over="ignore"):
        turns = w * dt
    if not (np.isfinite(turns).all() and np.isfinite(safe_norm(turns)).all()):
        raise NonFiniteError(
            "omega · dt overflows float64: one step would turn by more than 1e308 rad; use a "
            "smaller dt or omega",
            field="dt",
        )
    return program(turns, steps, np.full(len(w), frame == "body"), start=rotation)


def drive(
    position: Any,
    rotation: Array,
    forward: Any,
    speed: float,
    turn: Any,
    steps: int,
    frame: Frame,
) -> tuple[Array, Array]:
    """The document's motion samples generalised (docs/conventions.md §8).

    Every frame the model first moves ``speed`` along its current forward direction (``forward``
    in its own axes, turned by its rotation and normalised: ``VNorm(VTransformSR(...))``), then
    turns by ``turn``: about the world axes (sample 2's ``M = M * RotAxis(axis, rot)``; q' = t q)
    or about its own axes (q' = q t). Sample 1 is ``forward = (0, 0, -1)`` with the turn
    (0, r, 0): position += v (−sin ψ, 0, −cos ψ), then ψ += r.

    Parameters
    ----------
    position : array_like, shape (3,)
    rotation : ndarray, shape (4,)
        Initial rotation (unit quaternion).
    forward : array_like, shape (3,)
        Forward axis in the model's own axes; any non-zero length.
    turn : array_like, shape (3,)
        The per-frame turn as a rotation vector (radians).

    Returns
    -------
    positions : ndarray, shape (steps + 1, 3)
    rotations : ndarray, shape (steps + 1, 4)
        Frame 0 is the initial pose.
    """
    f = unit(as_array(forward, (3,), "forward"), "forward")
    p0 = as_array(position, (3,), "position")
    q = program(np.reshape(turn, (1, 3)), [steps], [frame == "body"], start=rotation)
    heading = quaternion.apply(q[:-1], f)
    positions = p0 + speed * np.concatenate([np.zeros((1, 3)), np.cumsum(heading, axis=0)])
    return positions, q


def model_matrix(rotation: Array, position: Array, *, vectors: matrix.Vectors) -> Array:
    """4x4 model matrices M = MR MP (docs/conventions.md §6, unit scale).

    In row convention the translation is the last row, m[3][0..2] (the DX Library's MATRIX, as
    sample 2 sets it); in column convention the matrix is transposed.

    Parameters
    ----------
    rotation : ndarray, shape (..., 4)
    position : ndarray, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 4, 4)
    """
    M = np.zeros((*rotation.shape[:-1], 4, 4))
    M[..., :3, :3] = matrix.from_quaternion(rotation, vectors="column")
    M[..., :3, 3] = position
    M[..., 3, 3] = 1.0
    return matrix.from_column(M, vectors)
