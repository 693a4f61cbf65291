"""One rotation at a time, in plain Python floats: the fast path for single-rotation requests.

The batched kernels of the other modules cost about 1 µs of NumPy call overhead per operation on
one-element arrays, which made a single rotation rendered in every form cost ~120 µs; the same
arithmetic on floats costs a few µs. Each function here is the scalar twin of one batched kernel,
written in the same order of operations; ``tests/core/test_single.py`` checks every one against
its twin (hypothesis, agreement to a few ulp), so the maths stays defined in one place.

Inputs are assumed valid (finite, non-zero where that matters): the callers check that first and
use the batched kernels, which raise the documented domain errors, for anything else.

Quaternions are (w, x, y, z) tuples; matrices are 3x3 tuples of rows in column convention
(v' = M v), like :func:`service.core.matrix.from_quaternion` with ``vectors="column"``.
"""

from __future__ import annotations

from math import atan2, cos, hypot, pi, sin, sqrt

from .euler import GIMBAL_LOCK_TOLERANCE, check_sequence

Quaternion = tuple[float, float, float, float]
Vector = tuple[float, float, float]
Matrix = tuple[Vector, Vector, Vector]

#: below this angle the series of axis_angle are used (the same threshold)
_SMALL = 1e-3
_TAU = 2.0 * pi


def norm(v: tuple[float, ...]) -> float:
    """Euclidean length, scaled like ``_arrays.safe_norm`` so that it neither over- nor
    underflows."""
    scale = max(abs(c) for c in v)
    if scale == 0.0:
        return 0.0
    return scale * sqrt(sum((c / scale) ** 2 for c in v))


def unit(v: tuple[float, ...]) -> tuple[float, ...]:
    """``_arrays.unit`` for one vector whose largest component is at least ``TINY``."""
    scale = max(abs(c) for c in v)
    w = [c / scale for c in v]
    n = sqrt(sum(c * c for c in w))
    return tuple(c / n for c in w)


def canonical(q: Quaternion) -> Quaternion:
    """``quaternion.canonical``: the sign with w > 0, or the first non-zero component > 0."""
    for c in q:
        if c != 0.0:
            if c < 0.0:
                w, x, y, z = q
                return (-w, -x, -y, -z)
            return q
    return q


def _turn(q: list[float], axis: int, angle: float, after: bool) -> None:
    """``euler.turn`` in place."""
    c, s = cos(0.5 * angle), sin(0.5 * angle)
    w, k = q[0], q[1 + axis]
    l1, l2 = 1 + (axis + 1) % 3, 1 + (axis + 2) % 3
    sign = s if after else -s
    a, b = q[l1], q[l2]
    q[0] = c * w - s * k
    q[1 + axis] = c * k + s * w
    q[l1] = c * a - sign * b
    q[l2] = c * b + sign * a


def from_euler(angles: Vector, sequence: str, frame: str) -> Quaternion:
    """``euler.to_quaternion`` (radians, angles in sequence order)."""
    axes = check_sequence(sequence, frame)
    q = [cos(0.5 * angles[0]), 0.0, 0.0, 0.0]
    q[1 + axes[0]] = sin(0.5 * angles[0])
    for n in (1, 2):
        _turn(q, axes[n], angles[n], frame == "extrinsic")
    return (q[0], q[1], q[2], q[3])


def from_axis_angle(axis: Vector, angle: float) -> Quaternion:
    """``axis_angle.to_quaternion`` for a non-zero axis."""
    x, y, z = unit(axis)
    half = 0.5 * angle
    s = sin(half)
    return (cos(half), x * s, y * s, z * s)


def from_rotvec(r: Vector) -> Quaternion:
    """``axis_angle.rotvec_to_quaternion`` for a vector whose length is finite."""
    theta = norm(r)
    if theta < _SMALL:
        t2 = theta * theta
        scale = 0.5 - t2 / 48.0 + t2 * t2 / 3840.0
    else:
        scale = sin(0.5 * theta) / theta
    return (cos(0.5 * theta), r[0] * scale, r[1] * scale, r[2] * scale)


def to_matrix(q: Quaternion) -> Matrix:
    """``matrix.from_quaternion(q, vectors="column")``."""
    w, x, y, z = q
    ww, xx, yy, zz = w * w, x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    return (
        (ww + xx - yy - zz, 2 * (xy - wz), 2 * (xz + wy)),
        (2 * (xy + wz), ww - xx + yy - zz, 2 * (yz - wx)),
        (2 * (xz - wy), 2 * (yz + wx), ww - xx - yy + zz),
    )


def to_euler(q: Quaternion, sequence: str, frame: str) -> tuple[Vector, bool]:
    """``euler.from_quaternion`` (Bernardes & Viollet 2022): angles and the gimbal-lock flag."""
    i, j, k = check_sequence(sequence, frame)
    extrinsic = frame == "extrinsic"
    if not extrinsic:
        i, k = k, i
    symmetric = i == k
    if symmetric:
        k = 3 - i - j
    sign = (i - j) * (j - k) * (k - i) // 2
    w = q[0]
    qi, qj, qk = q[1 + i], q[1 + j], q[1 + k] * sign
    if symmetric:
        a, b, c, d = w, qi, qj, qk
    else:
        a, b, c, d = w - qj, qi + qk, qj + w, qk - qi
    middle = 2.0 * atan2(hypot(c, d), hypot(a, b))
    half_sum = atan2(b, a)
    half_diff = atan2(d, c)
    near_zero = abs(middle) <= GIMBAL_LOCK_TOLERANCE
    near_pi = abs(middle - pi) <= GIMBAL_LOCK_TOLERANCE
    locked = near_zero or near_pi
    if locked:
        first = 2.0 * half_sum if near_zero else 2.0 * half_diff * (-1.0 if extrinsic else 1.0)
        third = 0.0
    elif extrinsic:
        first, third = half_sum - half_diff, half_sum + half_diff
    else:
        first, third = half_sum + half_diff, half_sum - half_diff
    if not symmetric:
        middle -= 0.5 * pi
        if extrinsic:
            third *= sign
        else:
            first *= sign
    return ((first + pi) % _TAU - pi, middle, (third + pi) % _TAU - pi), locked


def to_axis_angle(q: Quaternion) -> tuple[Vector, float]:
    """``axis_angle.from_quaternion``: unit axis ((1, 0, 0) for the identity), angle in [0, π]."""
    w, x, y, z = canonical(q)
    s = norm((x, y, z))
    angle = 2.0 * atan2(s, w)
    if s > 0:
        return (x / s, y / s, z / s), angle
    return (1.0, 0.0, 0.0), angle


def to_rotvec(q: Quaternion) -> Vector:
    """``axis_angle.quaternion_to_rotvec``: axis times angle, angle in [0, π]."""
    w, x, y, z = canonical(q)
    theta = 2.0 * atan2(norm((x, y, z)), abs(w))
    if theta < _SMALL:
        t2 = theta * theta
        scale = 2.0 + t2 / 12.0 + 7.0 * t2 * t2 / 2880.0
    else:
        scale = theta / sin(0.5 * theta)
    return (x * scale, y * scale, z * scale)


def from_mrp(p: Vector) -> Quaternion:
    """``mrp.to_quaternion``: vectors longer than 1 through their shadow −p/|p|²."""
    scale = max(abs(c) for c in p)
    if scale == 0.0:
        return (1.0, 0.0, 0.0, 0.0)
    u = [c / scale for c in p]
    uu = sum(c * c for c in u)
    v = (-(u[0] / uu) / scale, -(u[1] / uu) / scale, -(u[2] / uu) / scale)
    x, y, z = v if scale > 1.0 / sqrt(uu) else p
    pp = x * x + y * y + z * z
    return ((1.0 - pp) / (1.0 + pp), 2.0 * x / (1.0 + pp), 2.0 * y / (1.0 + pp),
            2.0 * z / (1.0 + pp))  # fmt: skip


def to_mrp(q: Quaternion) -> Vector:
    """``mrp.from_quaternion``: v / (1 + w) with w >= 0, so |p| <= 1."""
    w, x, y, z = canonical(q)
    return (x / (1.0 + w), y / (1.0 + w), z / (1.0 + w))
