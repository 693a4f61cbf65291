"""The torque-free rigid body (docs/conventions.md §10): L = I ω is conserved in the world frame.

Frames. The orientation q carries body coordinates to world coordinates (v_world = q v_body q̄).
"Body" components are along the body's own axes, in which the inertia tensor I is given and
constant; "world" components are along the fixed axes. ω_world = q ω_body q̄, L = I ω_body in
body components, and its world components q L q̄ do not change without torque.

Integrator. A Lie–Poisson splitting of the kinetic energy into exactly solvable parts (McLachlan,
"Explicit Lie-Poisson integration and the Euler equations", Phys. Rev. Lett. 71, 1993; Dullweber,
Leimkuhler & McLachlan, J. Chem. Phys. 107, 1997; Hairer, Lubich & Wanner, "Geometric Numerical
Integration", 2nd ed., section VII.5). In principal axes with the middle moment I_m,

    H = |L|² / (2 I_m) + (1/I_a − 1/I_m) L_a² / 2 + (1/I_b − 1/I_m) L_b² / 2.

The first term depends on |L| only; its flow is a rotation about the fixed world L, which commutes
with the rest and is applied in closed form at every frame. The flow of each other term is a turn
of the body about one of its principal axes, which turns body L the opposite way: both are exact
rotations, so |L| and world L are conserved to rounding whatever the step. The two terms are
composed by Strang splitting raised to fourth order by Yoshida's triple jump (Phys. Lett. A 150,
1990): symplectic and time-reversible, so the energy error stays bounded (no drift) and scales as
dt⁴; splitting off the middle moment makes its constant small. Measured over 10,000 steps of 1 %
of the rotation period: world L within 4e-13 relative, energy within 3e-8 relative (Strang alone
leaves ~3e-5 in the energy; RK4 on Euler's equations drifts in both).

The only sequential part is the body's angular momentum in principal axes (three numbers, seven
sub-turns per step), run as plain floats: NumPy's per-call overhead on 3-vectors made the same
loop about 30 times slower (measured). The orientations are then rebuilt from the recorded
sub-turn angles for all steps at once (a prefix product, :func:`service.core.motion.cumulative`).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import cos, sin
from typing import Any

import numpy as np

from . import axis_angle, matrix, quaternion
from ._arrays import TINY, Array, as_array, safe_norm
from .errors import InvalidInertiaError, NonFiniteError, RotationError, ShapeError
from .motion import cumulative

#: Largest accepted asymmetry max |I − Iᵀ| of an inertia tensor, relative to max |I|.
SYMMETRY_TOLERANCE = 1e-9
#: A tensor's smallest eigenvalue must exceed this fraction of the largest (its eigenvalues carry
#: rounding errors of about 1e-16 max |I|, so a smaller one is not distinguishable from zero).
DEFINITENESS_TOLERANCE = 1e-12

# Yoshida's triple jump S(w₁h) S(w₀h) S(w₁h) of the Strang step S(τ) = A(τ/2) B(τ) A(τ/2); the
# inner A halves merge, leaving seven sub-flows A B A B A B A per step, with these durations / h.
_W1 = 1.0 / (2.0 - 2.0 ** (1.0 / 3.0))
_W0 = 1.0 - 2.0 * _W1
_A_TIMES = (_W1 / 2, (_W1 + _W0) / 2, (_W0 + _W1) / 2, _W1 / 2)
_B_TIMES = (_W1, _W0, _W1)


@dataclass(frozen=True)
class Motion:
    """Frames 0 .. steps of a torque-free rigid body (radians, the inertia's units)."""

    time: Array  #: (n,) t = k dt
    rotation: Array  #: (n, 4) unit quaternions, body -> world
    omega_body: Array  #: (n, 3) angular velocity, body components
    omega_world: Array  #: (n, 3) angular velocity, world components
    momentum: Array  #: (n, 3) angular momentum L, world components
    energy: Array  #: (n,) kinetic energy ½ ω·Iω
    moments: Array  #: (3,) principal moments
    axes: Array  #: (3, 3) principal axes as rows, in body components (a proper rotation)

    def drift(self) -> tuple[float, float]:
        """How well the conserved quantities were kept: max |L(t) − L(0)| / |L(0)| and
        max |E(t) − E(0)| / E(0) over all frames (0 for a body at rest)."""
        L, E = self.momentum, self.energy
        momentum = float(np.max(safe_norm(L - L[0]))) / max(float(safe_norm(L[0])), TINY)
        energy = float(np.max(np.abs(E - E[0]))) / max(float(E[0]), TINY)
        return momentum, energy


def principal(inertia: Any) -> tuple[Array, Array]:
    """Principal moments and axes of an inertia tensor given in body axes.

    Parameters
    ----------
    inertia : array_like, shape (3,) or (3, 3)
        Principal moments (the body axes are the principal axes), or a full tensor, which must
        be symmetric (within :data:`SYMMETRY_TOLERANCE`) and positive definite. Real bodies also
        satisfy the triangle inequality I₁ + I₂ >= I₃; that is not required.

    Returns
    -------
    moments : ndarray, shape (3,)
    axes : ndarray, shape (3, 3)
        Rows are unit principal axes in body components, with det +1, so that
        I = axesᵀ diag(moments) axes.

    Raises
    ------
    InvalidInertiaError
        A moment or eigenvalue is not positive, or the tensor is not symmetric.
    """
    a = as_array(inertia, (), "inertia")
    if a.shape == (3,):
        moments = a
        if (moments <= 0).any():
            i = int(np.argmax(moments <= 0))
            raise InvalidInertiaError(
                f"principal moments must be positive, got {moments[i]:g}",
                field="inertia",
                index=(i,),
            )
        return moments, np.eye(3)
    if a.shape != (3, 3):
        raise ShapeError(
            f"inertia must be 3 principal moments or a 3x3 tensor, got shape {a.shape}",
            field="inertia",
        )
    # Scaled to max |entry| = 1 first: LAPACK does not converge on entries near 1e308.
    scale = float(np.max(np.abs(a))) or 1.0
    u = a / scale
    asymmetry = float(np.max(np.abs(u - u.T)))
    if asymmetry > SYMMETRY_TOLERANCE:
        raise InvalidInertiaError(
            f"inertia tensor is not symmetric (max |I − Iᵀ| = {asymmetry * scale:.3g})",
            field="inertia",
        )
    w, V = np.linalg.eigh(0.5 * (u + u.T))
    if w[0] <= DEFINITENESS_TOLERANCE * max(w[2], 0.0):
        raise InvalidInertiaError(
            f"inertia tensor is not positive definite (eigenvalues {(w * scale).tolist()})",
            field="inertia",
        )
    moments = w * scale
    if not np.isfinite(moments).all():
        raise NonFiniteError("the principal moments overflow float64", field="inertia")
    if np.linalg.det(V) < 0:
        V[:, 2] = -V[:, 2]
    return moments, np.ascontiguousarray(V.T)


def _spin(L: Array, moments: Array, dt: float, steps: int) -> tuple[Array, Array, int]:
    """Run the splitting on the principal-axis angular momentum.

    Returns the sub-turn angles (steps, 7), the momentum after every step (steps, 3) and the
    index m of the middle moment. Sub-turns alternate about principal axes a = m + 1 and
    b = m + 2 (mod 3), a cyclic relabelling, so (a, b, m) is a right-handed triple.
    """
    m = int(np.argsort(moments)[1])
    a, b = (m + 1) % 3, (m + 2) % 3
    ca = 1.0 / moments[a] - 1.0 / moments[m]
    cb = 1.0 / moments[b] - 1.0 / moments[m]
    stages = [
        (float(ca * ta * dt), float(cb * tb * dt))
        for ta, tb in zip(_A_TIMES[:3], _B_TIMES, strict=True)
    ]
    last = float(ca * _A_TIMES[-1] * dt)
    # |x|, |y| <= |L| throughout, so this bounds every sub-turn angle (math.cos(inf) would raise).
    largest = max(abs(k) for k in (last, *(k for stage in stages for k in stage)))
    if not largest * float(safe_norm(L)) < 1e300:
        raise NonFiniteError(
            "the body would turn by more than 1e300 rad in one step; use a smaller dt",
            field="dt",
        )
    x, y, z = float(L[a]), float(L[b]), float(L[m])
    out: list[float] = []
    record = out.append
    for _ in range(steps):
        # A for a time τ: ω = ca x e_a turns the body by φ = ca x τ about e_a and body L by −φ;
        # B: the same about e_b with cb y.
        for ka, kb in stages:
            p = ka * x
            c, s = cos(p), sin(p)
            y, z = c * y + s * z, c * z - s * y
            record(p)
            p = kb * y
            c, s = cos(p), sin(p)
            z, x = c * z + s * x, c * x - s * z
            record(p)
        p = last * x
        c, s = cos(p), sin(p)
        y, z = c * y + s * z, c * z - s * y
        out += (p, x, y, z)
    rows = np.array(out).reshape(steps, 10)
    momentum = np.empty((steps, 3))
    momentum[:, [a, b, m]] = rows[:, 7:]
    return rows[:, :7], momentum, m


def simulate(
    inertia: Any,
    rotation: Array,
    omega: Any,
    dt: float,
    steps: int,
    *,
    omega_frame: quaternion.Frame = "body",
) -> Motion:
    """Integrate a torque-free rigid body for ``steps`` steps of ``dt`` (see the module doc).

    Parameters
    ----------
    inertia : array_like, shape (3,) or (3, 3)
        Principal moments or a symmetric positive-definite tensor, in body axes (see
        :func:`principal`).
    rotation : ndarray, shape (4,)
        Initial orientation, body -> world (unit quaternion).
    omega : array_like, shape (3,)
        Initial angular velocity, radians per unit time, in ``omega_frame`` components.
    dt : float
        Step, > 0.
    steps : int
        Number of steps, >= 0.

    Returns
    -------
    Motion
        ``steps + 1`` frames, frame 0 the initial state.
    """
    if not (np.isfinite(dt) and dt > 0):
        raise RotationError(f"dt must be a positive finite number, got {dt!r}", field="dt")
    moments, axes = principal(inertia)
    w = as_array(omega, (3,), "omega")
    if omega_frame == "world":
        w = quaternion.apply(quaternion.conjugate(rotation), w)
    to_principal = matrix.to_quaternion(axes.T, vectors="column")  # principal -> body
    # Euler's equations are homogeneous in I: the body moves the same in any unit of inertia.
    # So it is integrated with the moments scaled to a largest of 1, and only L and E are scaled
    # back; otherwise I ω can underflow (1e-300 x 1e-300 is 0 in float64) and ω = L / I with it.
    scale = float(moments.max())
    unit = moments / scale
    if not np.isfinite(1.0 / unit.min()):
        raise InvalidInertiaError(
            f"the principal moments are too far apart for float64 (smallest / largest = "
            f"{unit.min():.3g}): their inverses overflow",
            field="inertia",
        )
    w_principal = axes @ w
    L0 = unit * w_principal
    if not np.isfinite(L0 * scale).all():
        raise NonFiniteError("the angular momentum I ω overflows float64", field="omega")
    angles, momentum, m = _spin(L0, unit, dt, steps)

    start = quaternion.multiply(rotation, to_principal)  # principal -> world
    # Each step turns the body about principal axes a, b, a, b, a, b, a (body frame: q E₁ ⋯ E₇).
    a, b = (m + 1) % 3, (m + 2) % 3
    turn = np.zeros((steps, 4))
    per_step = np.concatenate([start[None], quaternion.identity((steps,))])
    for k in range(7):
        turn[:, 1:] = 0.0
        turn[:, 0] = np.cos(0.5 * angles[:, k])
        turn[:, 1 + (b if k % 2 else a)] = np.sin(0.5 * angles[:, k])
        per_step[1:] = quaternion.multiply(per_step[1:], turn)
    q = cumulative(per_step, quaternion.multiply, "body")
    L_principal = np.concatenate([L0[None], momentum])
    time: Array = np.arange(steps + 1, dtype=np.float64) * dt
    L_world = quaternion.apply(start, L0)
    # The |L|²/(2 I_m) part: a turn about the fixed world L by |L| t / I_m.
    precession = axis_angle.rotvec_to_quaternion(L_world[None, :] * (time / unit[m])[:, None])
    q = quaternion.multiply(precession, q)
    body = quaternion.multiply(q, quaternion.conjugate(to_principal))

    omega_principal = L_principal / unit
    omega_principal[0] = w_principal  # frame 0 is the input, not L / I rebuilt from it
    omega_body = omega_principal @ axes
    omega_body[0] = w
    return Motion(
        time=time,
        rotation=body / quaternion.norm(body)[:, None],
        omega_body=omega_body,
        omega_world=quaternion.apply(q, omega_principal),
        momentum=quaternion.apply(q, L_principal) * scale,
        energy=0.5 * np.sum(L_principal * omega_principal, axis=1) * scale,
        moments=moments,
        axes=axes,
    )
