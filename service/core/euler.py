"""Euler and Cardan angles: all 12 axis sequences, extrinsic and intrinsic.

A sequence is three lowercase axis letters with no axis twice in a row: six Tait–Bryan sequences
(all three axes, e.g. "xyz") and six proper Euler ones (first axis repeated, e.g. "zxz"). Angles
are given in sequence order.

- ``extrinsic``: rotate about the fixed (world) axes, first about sequence[0] by angles[0], then
  sequence[1], then sequence[2]. In quaternions q = q₃ q₂ q₁. scipy spells this lowercase.
- ``intrinsic``: rotate about the body's axes as they move. q = q₁ q₂ q₃; scipy spells it
  uppercase. Intrinsic "xyz" with angles (a, b, c) is extrinsic "zyx" with (c, b, a).

The design document's Cardan angles are extrinsic "xyz": v' = v Rx Ry Rz in row convention, DX
Library's ``MV1SetRotationXYZ`` and scipy's ``from_euler("xyz", ...)``.
"""

from __future__ import annotations

from typing import Any, Literal, get_args

import numpy as np
from numpy.typing import NDArray

from ._arrays import Array, as_array, blockwise, components
from .errors import InvalidSequenceError

Frame = Literal["extrinsic", "intrinsic"]
Sequence = Literal[
    "xyz", "xzy", "yxz", "yzx", "zxy", "zyx",  # Tait–Bryan
    "xyx", "xzx", "yxy", "yzy", "zxz", "zyz",  # proper Euler
]  # fmt: skip
SEQUENCES: tuple[Sequence, ...] = get_args(Sequence)

#: The middle angle counts as locked within this many radians of its singular values (±π/2 for
#: Tait–Bryan, 0 and π for proper Euler); the same threshold as scipy.
GIMBAL_LOCK_TOLERANCE = 1e-7

_AXIS = {"x": 0, "y": 1, "z": 2}


def check_sequence(sequence: str, frame: str) -> tuple[int, int, int]:
    """Axis indices of a valid sequence; :class:`InvalidSequenceError` otherwise."""
    if sequence not in SEQUENCES:
        raise InvalidSequenceError(
            f"sequence must be one of {', '.join(SEQUENCES)} (three lowercase axes, no axis "
            f"twice in a row), got {sequence!r}",
            field="sequence",
        )
    if frame not in ("extrinsic", "intrinsic"):
        raise InvalidSequenceError(
            f"frame must be 'extrinsic' or 'intrinsic', got {frame!r}", field="frame"
        )
    i, j, k = (_AXIS[a] for a in sequence)
    return i, j, k


def turn(q: Array, axis: int, angle: Array, *, after: bool) -> Array:
    """q composed with the elementary rotation e = (cos a/2; sin a/2 along ``axis``): the
    Hamilton product e q (``after=True``: e applied after q) or q e (``after=False``).

    The same product as :func:`quaternion.multiply`, written out for a factor with two non-zero
    components: Euler angles are three such factors, and this takes a third of the arithmetic.

    Parameters
    ----------
    q : ndarray, shape (..., 4)
    axis : {0, 1, 2}
        x, y or z.
    angle : ndarray, shape (...)
        Radians.
    """
    c, s = np.cos(0.5 * angle), np.sin(0.5 * angle)
    parts = components(q)
    w, k = parts[0], parts[1 + axis]
    # l1, l2 follow the axis cyclically (x: y, z; y: z, x; z: x, y), so ê_axis × ê_l1 = ê_l2
    l1, l2 = 1 + (axis + 1) % 3, 1 + (axis + 2) % 3
    sign = s if after else -s
    out = np.empty(np.broadcast_shapes(parts.shape, (4, *np.shape(angle))))
    out[0] = c * w - s * k
    out[1 + axis] = c * k + s * w
    out[l1] = c * parts[l1] - sign * parts[l2]
    out[l2] = c * parts[l2] + sign * parts[l1]
    return out.transpose((*range(1, out.ndim), 0))


def to_quaternion(angles: Any, sequence: str, frame: Frame) -> Array:
    """Unit quaternions of Euler angles (radians).

    Parameters
    ----------
    angles : array_like, shape (..., 3)
        In sequence order.
    sequence : str
        One of :data:`SEQUENCES`.
    frame : {"extrinsic", "intrinsic"}

    Returns
    -------
    ndarray, shape (..., 4)
    """
    axes = check_sequence(sequence, frame)
    a = as_array(angles, (3,), "angles")
    return _to_quaternion(a, axes, frame == "extrinsic")


@blockwise(1)
def _to_quaternion(a: Array, axes: tuple[int, int, int], extrinsic: bool) -> Array:
    # extrinsic: q = q3 q2 q1, each turn after the previous one; intrinsic: q = q1 q2 q3
    q = np.zeros((*a.shape[:-1], 4))
    q[..., 0] = np.cos(0.5 * a[..., 0])  # q1 itself, the first elementary rotation
    q[..., 1 + axes[0]] = np.sin(0.5 * a[..., 0])
    for n in (1, 2):
        q = turn(q, axes[n], a[..., n], after=extrinsic)
    return q


@blockwise(1)
def from_quaternion(q: Array, sequence: str, frame: Frame) -> tuple[Array, NDArray[np.bool_]]:
    """Euler angles of unit quaternions, with a gimbal-lock flag.

    Direct quaternion method of Bernardes & Viollet, "Quaternion to Euler angles conversion: A
    direct, general and computationally efficient method", PLoS ONE 17(11), 2022 (the algorithm
    scipy uses). It needs no matrix, and stays finite and accurate up to the singularity.

    Ranges: first and third angle in [−π, π); the middle one in [−π/2, π/2] for Tait–Bryan and
    [0, π] for proper Euler sequences. At gimbal lock (the middle angle within
    :data:`GIMBAL_LOCK_TOLERANCE` of a singular value) only the sum or difference of the outer
    angles is determined; the third angle is then set to 0 and the flag is raised, as in scipy.
    The angles returned always reproduce the rotation.

    Returns
    -------
    angles : ndarray, shape (..., 3)
    gimbal_lock : ndarray of bool, shape (...)
    """
    i, j, k = check_sequence(sequence, frame)
    extrinsic = frame == "extrinsic"
    if not extrinsic:  # intrinsic abc is extrinsic cba with the angles reversed
        i, k = k, i
    symmetric = i == k
    if symmetric:
        k = 3 - i - j
    sign = (i - j) * (j - k) * (k - i) // 2  # +1 for an even permutation of (x, y, z)
    w = q[..., 0]
    qi, qj, qk = q[..., 1 + i], q[..., 1 + j], q[..., 1 + k] * sign
    if symmetric:
        a, b, c, d = w, qi, qj, qk
    else:  # rotate the frame by π/2 about the middle axis to reduce to the symmetric case
        a, b, c, d = w - qj, qi + qk, qj + w, qk - qi

    angles, locked = symmetric_angles(a, b, c, d, extrinsic)
    if not symmetric:
        angles[1] = angles[1] - 0.5 * np.pi
        angles[2 if extrinsic else 0] = angles[2 if extrinsic else 0] * sign
    # The middle angle is in range by construction; wrapping it would turn π into −π.
    for n in (0, 2):
        angles[n] = (angles[n] + np.pi) % (2.0 * np.pi) - np.pi
    out: Array = np.stack(angles, axis=-1)
    return out, locked


def symmetric_angles(
    a: Array, b: Array, c: Array, d: Array, extrinsic: bool
) -> tuple[list[Array], NDArray[np.bool_]]:
    """The step of Bernardes & Viollet's method shared by every sequence: the angles, in
    sequence order, of a symmetric sequence (first axis = third) from the quaternion's parts
    (a, b, c, d) along (1, first axis, second axis, their cross product), and the lock flag.

    At gimbal lock (the middle angle within :data:`GIMBAL_LOCK_TOLERANCE` of 0 or π) the whole
    turn of the outer axes goes into the first angle in sequence order and the third is 0. The
    outer angles are not wrapped yet; the middle one is in [0, π].
    """
    middle = 2.0 * np.arctan2(np.hypot(c, d), np.hypot(a, b))
    half_sum = np.arctan2(b, a)
    half_diff = np.arctan2(d, c)
    near_zero = np.abs(middle) <= GIMBAL_LOCK_TOLERANCE
    near_pi = np.abs(middle - np.pi) <= GIMBAL_LOCK_TOLERANCE
    locked = near_zero | near_pi

    first = np.where(locked, 0.0, half_sum - half_diff)
    third = np.where(locked, 0.0, half_sum + half_diff)
    locked_first = np.where(
        near_zero, 2.0 * half_sum, 2.0 * half_diff * (-1.0 if extrinsic else 1.0)
    )
    if extrinsic:
        return [np.where(locked, locked_first, first), middle, third], locked
    return [np.where(locked, locked_first, third), middle, first], locked


def cardan_to_quaternion(angles: Any) -> Array:
    """Quaternions of Cardan angles (θx, θy, θz): X, then Y, then Z about the fixed axes."""
    return to_quaternion(angles, "xyz", "extrinsic")


def quaternion_to_cardan(q: Array) -> tuple[Array, NDArray[np.bool_]]:
    """Cardan angles (θx, θy, θz) and gimbal-lock flags (θy = ±π/2) of unit quaternions."""
    return from_quaternion(q, "xyz", "extrinsic")
