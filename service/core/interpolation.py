"""Interpolating rotations between keys (docs/conventions.md §9).

Keys are unit quaternions qᵢ at strictly increasing times tᵢ; a sample time t falls in the
segment [tᵢ, tᵢ₊₁] (the last key's time in the last segment), at the fraction u = (t − tᵢ)/Δtᵢ.
ρᵢ is the rotation vector of qᵢ⁻¹ qᵢ₊₁: the turn from key i to key i+1 about the body's axes;
exp(r) is the quaternion of the rotation vector r, (cos |r|/2; r/|r| sin |r|/2).

- ``slerp``: q(t) = qᵢ exp(u ρᵢ). It turns about one axis at the constant rate ρᵢ/Δtᵢ, so equal
  steps in t give equal angles (Shoemake, "Animating rotation with quaternion curves", 1985).
  Through several keys it is continuous, but the angular velocity jumps at every key.
- ``nlerp``: ((1 − u) qᵢ + u qᵢ₊₁) / |…|: the same path as slerp, not at a constant rate (faster in
  the middle of a segment), cheaper and common in game engines.
- ``spline``: q(t) = qᵢ exp(rᵢ(t)) with rᵢ a cubic polynomial, rᵢ(tᵢ) = 0, rᵢ(tᵢ₊₁) = ρᵢ, the
  angular velocity continuous at every key and the angular acceleration continuous at interior
  keys (C2). This is scipy's ``RotationSpline`` (same boundary conditions: the first and last key
  turn at the slerp rate of their segment; same fixed-point iteration for the nonlinear
  continuity condition), after Stagg, "Smooth attitude interpolation" (scipy's reference).
- ``cardan_lerp``: the keys' Cardan angles (as :func:`euler.quaternion_to_cardan` gives them,
  the outer ones in [−π, π)) interpolated linearly. A comparison, not a method to use: equal
  steps in t give unequal angles, and the path is not the shortest — the design document's
  point about why quaternions are used for interpolation.

Shortest arc: between keys slerp, nlerp and the spline turn by at most π (q and −q are the same
rotation, so a key followed by its own negative stays put). With ``shortest=False`` slerp and nlerp
keep the sign as given: from q to q' they follow the 4D great-circle arc, which turns by up to 2π;
keys exactly opposite (q to −q) still stay put, since no axis is defined for that full turn.

Angular velocity ω is reported in the body frame, q̄ q̇ = (0; ω/2), in radians per unit of time;
the world-frame vector is q ω q̄ (``quaternion.apply(q, ω)``). At a key the velocity of the
segment that starts there is reported (the last key: of the segment that ends there).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from . import axis_angle, euler, quaternion
from ._arrays import TINY, Array, as_array, blockwise, safe_norm
from .errors import (
    KeyTimesError,
    NonFiniteError,
    OutOfRangeError,
    ShapeError,
    SplineDivergenceError,
    ZeroNormError,
    first_index,
)

#: The methods between two keys, and all methods (the spline needs its neighbours' keys).
SlerpMethod = Literal["slerp", "nlerp", "cardan_lerp"]
Method = Literal[SlerpMethod, "spline"]
Extrapolation = Literal["error", "clamp", "extrapolate"]

#: scipy's RotationSpline constants: at most this many fixed-point iterations, stopped once every
#: angular-rate update is below TOLERANCE (1 + |rate|).
SPLINE_ITERATIONS = 10
SPLINE_TOLERANCE = 1e-9
#: Unlike scipy, which stops after SPLINE_ITERATIONS whether or not the rates have settled (and
#: then returns a spline whose angular acceleration jumps at the keys), the iteration goes on up
#: to this many solves while scipy's stopping test fails; where scipy's 10 solves settle the
#: answers are identical. Measured on 3,000 random timelines of 3-7 keys (gaps 0.01-2, turns up
#: to π) and 500 of 10-60 random keys: after 10 solves the acceleration jumps by more than 1e-3
#: at a key in 6 % and 76 % of them, after 100 solves in 1.7 % and 18 %, and most of those never
#: settle (1.7 % and 15 % after 200). A solve of 10,000 keys takes ~8 ms.
SPLINE_MAX_ITERATIONS = 100
#: A spline whose angular acceleration still jumps at an interior key by more than this fraction
#: of its size there (or of the rate over the shorter neighbouring segment, where the
#: acceleration is near zero) is an error (SplineDivergenceError), not an answer: it is not C2.
#: Settled splines stay below 1e-7; evenly spaced random keys below 1e-8 (after scipy's 10
#: solves, up to 1.3e-3).
SPLINE_C2_TOLERANCE = 1e-3

# Below this angle the coefficient functions of the rotation-vector kinematics are evaluated by
# their Taylor series (4 terms: exact to rounding there; the closed forms lose digits to
# cancellation as θ → 0).
_SERIES = 0.05


def check_times(times: Any) -> Array:
    """Key times as a float64 array of shape (n,), n >= 2, strictly increasing.

    Raises
    ------
    KeyTimesError
        Fewer than two keys, or a key time not after the one before it (``index`` = that key).
    """
    t = as_array(times, (), "time")
    if t.ndim != 1 or len(t) < 2:
        raise KeyTimesError("at least two keys are needed to interpolate", field="time")
    gaps = np.diff(t)
    if not np.isfinite(gaps).all():
        i = int(np.argmax(~np.isfinite(gaps))) + 1
        raise KeyTimesError(
            f"key {i} at time {t[i]:g} is too far from key {i - 1} at {t[i - 1]:g}: their "
            f"difference overflows float64",
            field="time",
            index=(i,),
        )
    bad = gaps <= 0
    if bad.any():
        i = int(np.argmax(bad)) + 1
        raise KeyTimesError(
            f"key times must be strictly increasing: key {i} at time {t[i]:g} does not come "
            f"after key {i - 1} at time {t[i - 1]:g}",
            field="time",
            index=(i,),
        )
    return t


def frame_count(span: float, rate: float) -> int:
    """Number of frames :func:`frame_times` returns; saturates (at 2⁶²) instead of overflowing,
    so that a limit can be checked before any work."""
    frames = min(span * rate, 2.0**62)
    return math.floor(frames + 1e-9) + 1


def frame_times(start: float, stop: float, rate: float) -> Array:
    """start, start + 1/rate, start + 2/rate, ... up to stop (a frame within 1e-9 of a frame
    period past stop is stop itself). ``rate`` > 0 frames per unit of time."""
    k = np.arange(frame_count(stop - start, rate))
    result: Array = np.minimum(start + k / rate, stop)
    return result


def relative_rotvec(q0: Array, q1: Array, *, shortest: bool = True) -> Array:
    """Rotation vectors ρ of q0⁻¹ q1, so that q1 = q0 exp(ρ) as rotations (body frame of q0).

    With ``shortest`` |ρ| <= π; otherwise the sign of q1 is kept and |ρ| < 2π (ρ = 0 when q1 is
    exactly −q0). Shapes (..., 4) -> (..., 3).
    """
    r = quaternion.multiply(quaternion.conjugate(q0), q1)
    if shortest:
        return axis_angle.quaternion_to_rotvec(r)
    s = safe_norm(r[..., 1:])
    safe = np.where(s > 0, s, 1.0)
    # 2 atan2(|v|, w) v/|v| keeps full precision for every angle in [0, 2π), tiny ones included.
    scale = np.where(s > 0, 2.0 * np.arctan2(s, r[..., 0]) / safe, 0.0)
    result: Array = r[..., 1:] * scale[..., None]
    return result


def slerp(q0: Array, q1: Array, u: Any, *, shortest: bool = True) -> Array:
    """Spherical linear interpolation q0 exp(u ρ) (see the module doc); q0 exactly at u = 0.

    Parameters
    ----------
    q0, q1 : ndarray, shape (..., 4)
        Unit quaternions.
    u : array_like, shape (...)
        Fractions; 0 is q0 and 1 is q1 (to rounding). Others extrapolate at the same rate.
    """
    rho = relative_rotvec(q0, q1, shortest=shortest)
    return _along(q0, *_arc(q0, rho), as_array(u, (), "u"))


def _arc(q0: Array, rho: Array) -> tuple[Array, Array]:
    """(m, θ) of the arc q0 exp(u ρ): θ = |ρ| and m = q0 (0; ρ/θ) (m = 0 when ρ = 0)."""
    theta = safe_norm(rho)
    axis = rho / np.where(theta > 0, theta, 1.0)[..., None]
    pure = np.concatenate([np.zeros_like(theta)[..., None], axis], axis=-1)
    return quaternion.multiply(q0, pure), theta


@blockwise(1, 1, 0, 0)
def _along(q0: Array, m: Array, theta: Array, u: Array) -> Array:
    """q0 exp(u ρ) = cos(uθ/2) q0 + sin(uθ/2) m: one sine and one cosine per sample, and unit
    length by construction (q0 and m are orthogonal unit quaternions)."""
    half = 0.5 * u * theta
    result: Array = np.cos(half)[..., None] * q0 + np.sin(half)[..., None] * m
    return result


# --- the methods: (keys, dt, segment, fraction u, shortest) -> (q, body angular velocity) -------

Index = NDArray[np.intp]
#: (q, body angular velocity, body angular acceleration or None where the method has none)
Motion = tuple[Array, Array, Array | None]
Evaluator = Callable[[Array, Array, Index, Array, bool], Motion]


def _slerp(keys: Array, dt: Array, seg: Index, u: Array, shortest: bool) -> Motion:
    rho = relative_rotvec(keys[:-1], keys[1:], shortest=shortest)
    m, theta = _arc(keys[:-1], rho)
    return _along(keys[seg], m[seg], theta[seg], u), rho[seg] / dt[seg][:, None], None


def _nlerp(keys: Array, dt: Array, seg: Index, u: Array, shortest: bool) -> Motion:
    q0, q1 = keys[seg], keys[seg + 1]
    if shortest:
        q1 = np.where((np.sum(q0 * q1, axis=-1) < 0)[:, None], -q1, q1)
    p = (1.0 - u[:, None]) * q0 + u[:, None] * q1
    n = safe_norm(p)
    if (n < TINY).any():
        raise ZeroNormError(
            "nlerp between opposite quaternions along the direct path passes through zero "
            f"(at sample {first_index(n < TINY)[0]}); use method slerp, or the shortest path",
            field="path",
        )
    q = p / n[:, None]
    dp = (q1 - q0) / dt[seg][:, None]
    dq = (dp - q * np.sum(q * dp, axis=-1)[:, None]) / n[:, None]
    return q, 2.0 * quaternion.multiply(quaternion.conjugate(q), dq)[:, 1:], None


_X, _Y, _Z = np.eye(3)


def _cardan_lerp(keys: Array, dt: Array, seg: Index, u: Array, shortest: bool) -> Motion:
    a = euler.quaternion_to_cardan(keys)[0]
    delta = a[seg + 1] - a[seg]
    angles = a[seg] + u[:, None] * delta
    rate = delta / dt[seg][:, None]
    q = euler.cardan_to_quaternion(angles)
    # q = qz qy qx (X, then Y, then Z about the fixed axes): ω_world = ż z + ẏ qz y + ẋ qz qy x
    qz = axis_angle.to_quaternion(_Z, angles[:, 2])
    qzy = quaternion.multiply(qz, axis_angle.to_quaternion(_Y, angles[:, 1]))
    world = (
        rate[:, 2:] * _Z
        + rate[:, 1:2] * quaternion.apply(qz, np.broadcast_to(_Y, rate.shape))
        + rate[:, :1] * quaternion.apply(qzy, np.broadcast_to(_X, rate.shape))
    )
    return q, quaternion.apply(quaternion.conjugate(q), world), None


def _series(theta: Array, exact: Callable[[Array], Array], coefficients: list[float]) -> Array:
    """``exact(θ)``, or below _SERIES its Taylor series Σ cₖ θ²ᵏ."""
    small = theta < _SERIES
    value = exact(np.where(small, 1.0, theta))
    poly = np.polynomial.polynomial.polyval(theta * theta, coefficients)
    result: Array = np.where(small, poly, value)
    return result


def _skew(r: Array) -> Array:
    """[r]ₓ with [r]ₓ v = r × v; (..., 3) -> (..., 3, 3)."""
    x, y, z = np.moveaxis(r, -1, 0)
    o = np.zeros_like(x)
    return np.stack(
        [np.stack([o, -z, y], -1), np.stack([z, o, -x], -1), np.stack([-y, x, o], -1)], -2
    )


def _rotvec_dot_to_rate(r: Array) -> Array:
    """The right Jacobian Jᵣ(r) = I − (1 − cos θ)/θ² [r]ₓ + (θ − sin θ)/θ³ [r]ₓ²: the body angular
    velocity of exp(r(t)) is Jᵣ(r) ṙ."""
    theta = safe_norm(r)
    k1 = _series(theta, lambda t: (1 - np.cos(t)) / t**2, [1 / 2, -1 / 24, 1 / 720, -1 / 40320])
    k2 = _series(theta, lambda t: (t - np.sin(t)) / t**3, [1 / 6, -1 / 120, 1 / 5040, -1 / 362880])
    K = _skew(r)
    result: Array = np.eye(3) - k1[..., None, None] * K + k2[..., None, None] * (K @ K)
    return result


def _rate_to_rotvec_dot(r: Array) -> Array:
    """Jᵣ(r)⁻¹ = I + [r]ₓ/2 + (1 − (θ/2) cot(θ/2))/θ² [r]ₓ² (|r| <= π)."""
    theta = safe_norm(r)
    k = _series(
        theta,
        lambda t: (1 - 0.5 * t / np.tan(0.5 * t)) / t**2,
        [1 / 12, 1 / 720, 1 / 30240, 1 / 1209600],
    )
    K = _skew(r)
    result: Array = np.eye(3) + 0.5 * K + k[..., None, None] * (K @ K)
    return result


def _acceleration_term(r: Array, rdot: Array) -> Array:
    """The part of the angular acceleration of exp(r(t)) that is quadratic in ṙ (scipy's
    ``_angular_acceleration_nonlinear_term``)."""
    theta = safe_norm(r)
    k1 = _series(
        theta,
        lambda t: (-t * np.sin(t) - 2 * (np.cos(t) - 1)) / t**4,
        [1 / 12, -1 / 180, 1 / 6720, -1 / 453600],
    )
    k2 = _series(
        theta,
        lambda t: (-2 * t + 3 * np.sin(t) - t * np.cos(t)) / t**5,
        [-1 / 60, 1 / 1260, -1 / 60480, 1 / 4989600],
    )
    k3 = _series(theta, lambda t: (t - np.sin(t)) / t**3, [1 / 6, -1 / 120, 1 / 5040, -1 / 362880])
    dp = np.sum(r * rdot, axis=-1)[..., None]
    cp = np.cross(r, rdot)
    result: Array = dp * (k1[..., None] * cp + k2[..., None] * np.cross(r, cp)) + k3[
        ..., None
    ] * np.cross(rdot, cp)
    return result


# One level of block cyclic reduction: its size m, and for its even rows D⁻¹, D⁻¹L and D⁻¹U, for
# its odd rows L and U.
_Level = tuple[int, Array, Array, Array, Array, Array]


def _mv(A: Array, v: Array) -> Array:
    """Stacked matrix-vector products A v: (..., 3, 3), (..., 3) -> (..., 3)."""
    result: Array = (A @ v[..., None])[..., 0]
    return result


def _inv(A: Array) -> Array:
    result: Array = np.linalg.inv(A).astype(np.float64, copy=False)
    return result


def _factor_block_tridiagonal(L: Array, D: Array, U: Array) -> tuple[list[_Level], Array]:
    """Factor the block tridiagonal matrix with 3x3 blocks Lₖ (left of the diagonal), Dₖ and Uₖ
    (right of it) for :func:`_solve_factored`; L₀ and Uₘ₋₁ are ignored.

    Block cyclic reduction: each level eliminates the even unknowns in one vectorised step,
    which halves the system, so there are log2(m) levels. Stable here because the spline's
    matrix is block diagonally dominant (Dₖ = 4(1/Δtₖ + 1/Δtₖ₊₁) I against off-diagonal blocks
    of norm at most 2/Δtₖ and (π/2)·2/Δtₖ₊₁). The spline solves with one matrix and new
    right-hand sides, so the matrix work is done once.
    """
    levels: list[_Level] = []
    L, U = L.copy(), U.copy()
    L[0], U[-1] = 0.0, 0.0
    while len(D) > 1:
        m = len(D)
        if m % 2 == 0:  # pad with a decoupled identity row, so that the last row is even
            zero = np.zeros((1, 3, 3))
            L, U = np.concatenate([L, zero]), np.concatenate([U, zero])
            D = np.concatenate([D, np.eye(3)[None]])
        Dinv = _inv(D[0::2])
        EL, EU = Dinv @ L[0::2], Dinv @ U[0::2]
        Lo, Uo = L[1::2], U[1::2]
        n = len(Lo)
        levels.append((m, Dinv, EL, EU, Lo, Uo))
        # odd rows with the even unknowns x_e = D⁻¹b − D⁻¹L x_{e−1} − D⁻¹U x_{e+1} substituted
        L, D, U = -Lo @ EL[:n], D[1::2] - Lo @ EU[:n] - Uo @ EL[1 : n + 1], -Uo @ EU[1 : n + 1]
    return levels, _inv(D)


def _solve_factored(factors: tuple[list[_Level], Array], b: Array) -> Array:
    """x with Lₖ xₖ₋₁ + Dₖ xₖ + Uₖ xₖ₊₁ = bₖ, given the factors of that matrix."""
    levels, last = factors
    reduced: list[Array] = []  # D⁻¹b of the even rows, per level
    for m, Dinv, _, _, Lo, Uo in levels:
        if m % 2 == 0:
            b = np.concatenate([b, np.zeros((1, 3))])
        Eb = _mv(Dinv, b[0::2])
        reduced.append(Eb)
        n = len(Lo)
        b = b[1::2] - _mv(Lo, Eb[:n]) - _mv(Uo, Eb[1 : n + 1])
    x = _mv(last, b)
    pad = np.zeros((1, 3))
    for (m, _, EL, EU, _, _), Eb in zip(reversed(levels), reversed(reduced), strict=True):
        even = Eb - _mv(EL, np.concatenate([pad, x])) - _mv(EU, np.concatenate([x, pad]))
        full = np.empty((len(even) + len(x), 3))
        full[0::2], full[1::2] = even, x
        x = full[:m]
    return x


def _spline_coefficients(keys: Array, dt: Array) -> tuple[Array, Array, Array]:
    """Per segment (C₃, C₂, C₁) with rᵢ = C₃u³ + C₂u² + C₁u in the segment's fraction u (scipy's
    algorithm, solved in a time unit where the longest segment lasts 1: the spline does not
    depend on the unit, and 1/Δt² then overflows only for segments 1e-154 times shorter).

    Raises :class:`SplineDivergenceError` when the solved spline is not C2 (see
    :data:`SPLINE_C2_TOLERANCE`)."""
    T = float(dt.max())
    h = dt / T
    rho = relative_rotvec(keys[:-1], keys[1:])
    rates = rho / h[:, None]
    omega = np.concatenate([rates[:1], rates])  # body rates at the keys; ends fixed, rest solved
    A = _rate_to_rotvec_dot(rho)
    if len(keys) > 2:
        Ainv = _rotvec_dot_to_rate(rho)
        inner = h[1:-1, None, None]
        L = np.concatenate([np.zeros((1, 3, 3)), 2 * Ainv[1:-1] / inner])
        U = np.concatenate([2 * A[1:-1] / inner, np.zeros((1, 3, 3))])
        D = (4 * (1 / h[:-1] + 1 / h[1:]))[:, None, None] * np.eye(3)
        # ρ/h² as (ρ/h)/h: h² underflows to 0 for h < 1e-162 (keys 1e-200 apart made 0/0)
        b0 = 6 * (rates[:-1] / h[:-1, None] + rates[1:] / h[1:, None])
        b0[0] -= 2 / h[0] * Ainv[0] @ omega[0]
        b0[-1] -= 2 / h[-1] * A[-1] @ omega[-1]
        factors = _factor_block_tridiagonal(L, D, U)
        # A diverging iteration overflows; _check_c2 refuses what it leaves (NaN included).
        with np.errstate(over="ignore", invalid="ignore"):
            for _ in range(SPLINE_MAX_ITERATIONS):  # a small number of vectorised solves
                rdot = _mv(A[:-1], omega[1:-1])
                new = _solve_factored(factors, b0 - _acceleration_term(rho[:-1], rdot))
                # scipy's test in the original time unit: |Δω| < TOL (1 + |ω|), ω = new / T
                done = np.all(np.abs(new - omega[1:-1]) < SPLINE_TOLERANCE * (T + np.abs(new)))
                omega[1:-1] = new
                if done or not np.isfinite(new).all():
                    break
    H = h[:, None]
    with np.errstate(over="ignore", invalid="ignore"):
        C1 = omega[:-1] * H
        rdot_end = H * _mv(A, omega[1:])  # dr/du at the end of each segment
        C3, C2 = -2 * rho + C1 + rdot_end, 3 * rho - 2 * C1 - rdot_end
        if len(keys) > 2:
            _check_c2(rho, h, omega, C3, C2, C1)
    return C3, C2, C1


def _check_c2(rho: Array, h: Array, omega: Array, C3: Array, C2: Array, C1: Array) -> None:
    """Refuse a spline whose angular acceleration jumps at an interior key.

    The acceleration of exp(r(u)) over a segment of length h is β/h² with
    β = Jᵣ(r) r'' + N(r, r') (u-derivatives; N is the part quadratic in r'). At key k the
    segment before ends (u = 1, r = ρ) and the one after starts (u = 0, r = 0, where β = r'').
    Both are compared in the time unit of the shorter of the two segments, which never
    overflows."""
    left_r1 = 3 * C3[:-1] + 2 * C2[:-1] + C1[:-1]
    left_r2 = 6 * C3[:-1] + 2 * C2[:-1]
    beta_left = _mv(_rotvec_dot_to_rate(rho[:-1]), left_r2) + _acceleration_term(rho[:-1], left_r1)
    beta_right = 2 * C2[1:]
    shorter = np.minimum(h[:-1], h[1:])
    before = beta_left * ((shorter / h[:-1]) ** 2)[:, None]
    after = beta_right * ((shorter / h[1:]) ** 2)[:, None]
    jump = safe_norm(before - after)
    scale = np.maximum(np.maximum(safe_norm(before), safe_norm(after)),
                       safe_norm(omega[1:-1]) * shorter)  # fmt: skip
    settled = jump <= SPLINE_C2_TOLERANCE * scale  # False for NaN
    if not settled.all():
        ratio = np.where(settled, 0.0, np.nan_to_num(jump / scale, nan=np.inf))
        key = int(np.argmax(ratio)) + 1  # where it jumps most
        size = f"by {ratio[key - 1]:.0%} " if np.isfinite(ratio[key - 1]) else ""
        raise SplineDivergenceError(
            f"the spline's rate iteration does not settle: its angular acceleration jumps "
            f"{size}at key {key} (the keys turn too much for their spacing); add keys in "
            f"between or use method 'slerp'",
            field="keys",
            index=(key,),
        )


def _spline(keys: Array, dt: Array, seg: Index, u: Array, shortest: bool) -> Motion:
    if not shortest:
        raise ValueError("the spline always takes the shortest arc between keys")
    C = _spline_coefficients(keys, dt)
    bad = ~np.all(np.isfinite(np.concatenate(C, axis=-1)), axis=-1)
    if bad.any():
        raise _overflow(first_index(bad)[0], dt)
    C3, C2, C1 = (c[seg] for c in C)
    U = u[:, None]
    r = ((C3 * U + C2) * U + C1) * U
    step = dt[seg][:, None]
    rdot = ((3 * C3 * U + 2 * C2) * U + C1) / step
    rddot = (6 * C3 * U + 2 * C2) / step / step  # not / step²: that underflows for tiny steps
    q = quaternion.multiply(keys[seg], axis_angle.rotvec_to_quaternion(r))
    J = _rotvec_dot_to_rate(r)
    # the body angular acceleration of exp(r(t)): Jᵣ(r) r̈ + the part quadratic in ṙ (scipy's)
    return q, _mv(J, rdot), _mv(J, rddot) + _acceleration_term(r, rdot)


def _overflow(segment: int, dt: Array) -> NonFiniteError:
    key = segment + 1
    return NonFiniteError(
        f"the angular velocity or acceleration between keys {key - 1} and {key} overflows "
        f"float64: their times "
        f"are too close together ({dt[segment]:.3g} apart) for the turn between them",
        field="time",
        index=(key,),
    )


METHODS: dict[str, Evaluator] = {
    "slerp": _slerp,
    "nlerp": _nlerp,
    "spline": _spline,
    "cardan_lerp": _cardan_lerp,
}


def sample(
    keys: Array,
    key_times: Any,
    times: Any,
    *,
    method: Method = "slerp",
    extrapolation: Extrapolation = "error",
    shortest: bool = True,
) -> tuple[Array, Array]:
    """Rotations and angular velocities of a keyframe timeline at the given times:
    :func:`evaluate` without the angular acceleration."""
    q, omega, _ = evaluate(keys, key_times, times, method=method, extrapolation=extrapolation,
                           shortest=shortest)  # fmt: skip
    return q, omega


def evaluate(
    keys: Array,
    key_times: Any,
    times: Any,
    *,
    method: Method = "slerp",
    extrapolation: Extrapolation = "error",
    shortest: bool = True,
) -> Motion:
    """Rotations, angular velocities and (for the spline) angular accelerations of a keyframe
    timeline at the given times.

    Parameters
    ----------
    keys : ndarray, shape (n, 4)
        Unit quaternions (w, x, y, z), n >= 2.
    key_times : array_like, shape (n,)
        Strictly increasing.
    times : array_like, shape (m,)
        Sample times, any order.
    method : {"slerp", "nlerp", "spline", "cardan_lerp"}
        See the module doc.
    extrapolation : {"error", "clamp", "extrapolate"}
        For times outside [t₀, tₙ₋₁]: ``"error"`` raises :class:`OutOfRangeError` naming the first
        one; ``"clamp"`` holds the first or last key (angular velocity 0); ``"extrapolate"``
        keeps turning at the end key's angular velocity, q(t) = q(tₙ₋₁) exp((t − tₙ₋₁) ω(tₙ₋₁))
        (and likewise before t₀), which continues the motion smoothly. Either way the angular
        acceleration is 0 there.
    shortest : bool
        Shortest arc between keys (default); False keeps the keys' signs (slerp and nlerp).

    Returns
    -------
    q : ndarray, shape (m, 4)
        Unit quaternions, sign not canonicalised; at a key's time exactly that key.
    omega : ndarray, shape (m, 3)
        Body-frame angular velocity, radians per unit of time.
    alpha : ndarray, shape (m, 3), or None
        Body-frame angular acceleration dω/dt, radians per unit of time squared (the spline;
        None for the other methods, whose velocity jumps at the keys). The world-frame
        acceleration is q α q̄, since d/dt (q ω q̄) = q (ω × ω + α) q̄. At a key, that of the
        segment that starts there (the spline is C2, so both agree).

    Raises
    ------
    KeyTimesError, OutOfRangeError, ShapeError
    SplineDivergenceError
        The spline's rate iteration does not settle (see :data:`SPLINE_C2_TOLERANCE`).
    ZeroNormError
        nlerp with ``shortest=False`` through exactly opposite keys.
    """
    kt = check_times(key_times)
    if keys.shape != (len(kt), 4):
        raise ShapeError(f"{len(kt)} key times need keys of shape ({len(kt)}, 4)", field="keys")
    t = as_array(times, (), "times").reshape(-1)
    outside = (t < kt[0]) | (t > kt[-1])
    if extrapolation == "error" and outside.any():
        i = first_index(outside)
        raise OutOfRangeError(
            f"time {t[i]:g} is outside the keys' span [{kt[0]:g}, {kt[-1]:g}]; set extrapolation "
            f'to "clamp" or "extrapolate" to sample there',
            field="times",
            index=i,
        )
    tc = np.clip(t, kt[0], kt[-1])
    dt = np.diff(kt)
    seg = np.clip(np.searchsorted(kt, tc, side="right") - 1, 0, len(kt) - 2)
    u = (tc - kt[seg]) / dt[seg]
    q, omega, alpha = METHODS[method](keys, dt, seg, u, shortest)
    rates = omega if alpha is None else np.concatenate([omega, alpha], axis=-1)
    bad = ~np.all(np.isfinite(rates), axis=-1)
    if bad.any():
        raise _overflow(int(seg[first_index(bad)]), dt)
    # Exactly the keys at their own times, whatever the method's rounding (or, for cardan_lerp,
    # the up to 2e-7 rad of Cardan angles read back at gimbal lock).
    q = np.where((u == 0)[:, None], keys[seg], q)
    q = np.where((u == 1)[:, None], keys[seg + 1], q)
    if alpha is not None and extrapolation != "error":
        alpha = np.where(outside[:, None], 0.0, alpha)
    if extrapolation == "clamp":
        omega = np.where(outside[:, None], 0.0, omega)
    elif extrapolation == "extrapolate" and outside.any():
        turn = (t - tc)[:, None] * omega
        far = ~np.all(np.isfinite(turn), axis=-1)
        if far.any():
            i = first_index(far)
            raise OutOfRangeError(
                f"time {t[i]:g} is too far outside the keys to extrapolate: the turn overflows "
                f"float64",
                field="times",
                index=i,
            )
        q = np.where(
            outside[:, None], quaternion.multiply(q, axis_angle.rotvec_to_quaternion(turn)), q
        )
    return q, omega, alpha
