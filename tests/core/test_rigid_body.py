"""The torque-free rigid body: analytic cases, an independent ODE oracle and conservation."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from service.core import axis_angle, quaternion, rigid_body
from service.core.errors import InvalidInertiaError, ShapeError

from ..helpers import random_quaternions, rotation_distance

Q0 = quaternion.normalize([0.9, 0.1, -0.3, 0.2])


def period(omega: np.ndarray) -> float:
    return float(2 * np.pi / np.linalg.norm(omega))


def rotated_tensor(moments: list[float], q: np.ndarray) -> np.ndarray:
    """The tensor whose principal axes are the columns of the rotation q."""
    V = quaternion.apply(q, np.eye(3)).T  # columns: the turned x, y, z axes
    tensor: np.ndarray = V @ np.diag(moments) @ V.T
    return tensor


def test_principal_moments_pass_through() -> None:
    moments, axes = rigid_body.principal([3.0, 1.0, 2.0])
    np.testing.assert_array_equal(moments, [3, 1, 2])
    np.testing.assert_array_equal(axes, np.eye(3))


def test_principal_axes_of_a_tensor() -> None:
    tensor = rotated_tensor([1.0, 2.0, 3.0], Q0)
    moments, axes = rigid_body.principal(tensor)
    np.testing.assert_allclose(moments, [1, 2, 3], atol=1e-14)
    np.testing.assert_allclose(axes.T @ np.diag(moments) @ axes, tensor, atol=1e-14)
    assert np.linalg.det(axes) == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize(
    ("inertia", "index"),
    [
        ([1.0, 0.0, 2.0], (1,)),
        ([1.0, 2.0, -3.0], (2,)),
        ([[1, 0, 0], [0.5, 1, 0], [0, 0, 1]], ()),  # not symmetric
        ([[1, 0, 0], [0, -1, 0], [0, 0, 1]], ()),  # indefinite
        ([[1, 1, 0], [1, 1, 0], [0, 0, 1]], ()),  # singular
        ([[0, 0, 0], [0, 0, 0], [0, 0, 0]], ()),
        ([[1, 0, 9e307], [0, 1, 0], [9e307, 0, 1]], ()),  # LAPACK alone does not converge
    ],
)
def test_invalid_inertia(inertia: list[float], index: tuple[int, ...]) -> None:
    with pytest.raises(InvalidInertiaError) as info:
        rigid_body.principal(inertia)
    assert info.value.field == "inertia"
    assert info.value.index == index


def test_huge_and_tiny_tensors_are_diagonalised() -> None:
    for size in (1e307, 1e-307):
        moments, axes = rigid_body.principal(rotated_tensor([1.0, 2.0, 3.0], Q0) * size)
        np.testing.assert_allclose(moments, np.array([1, 2, 3]) * size, rtol=1e-14)
        turned = quaternion.apply(Q0, np.eye(3))  # rows: the principal axes, up to sign
        np.testing.assert_allclose(np.abs(axes @ turned.T), np.eye(3), atol=1e-14)


def test_inertia_of_the_wrong_shape() -> None:
    with pytest.raises(ShapeError):
        rigid_body.principal([1.0, 2.0])


@pytest.mark.parametrize("moments", [[1.0, 1.0, 2.0], [2.0, 2.0, 1.0]])
def test_axisymmetric_body_precesses_as_the_analytic_solution(moments: list[float]) -> None:
    """I₁ = I₂: body ω turns about e₃ at Ω = (I₃ − I₁)/I₁ ω₃ while ω₃ stays; the orientation
    is q(t) = exp(t L_world / I₁) q₀ exp(−Ω t e₃) (Landau & Lifshitz, Mechanics, §33)."""
    I1, _, I3 = moments
    w0 = np.array([0.3, 0.4, 1.0])
    dt, n = 0.37 * period(w0), 300  # any step: the splitting is exact for a symmetric top
    r = rigid_body.simulate(moments, Q0, w0, dt, n)
    t = r.time
    Omega = (I3 - I1) / I1 * w0[2]
    c, s = np.cos(Omega * t), np.sin(Omega * t)
    expected = np.stack([c * w0[0] - s * w0[1], s * w0[0] + c * w0[1], 0 * t + w0[2]], axis=1)
    np.testing.assert_allclose(r.omega_body, expected, rtol=0, atol=1e-12)
    L = quaternion.apply(Q0, np.array(moments) * w0)
    spin = axis_angle.rotvec_to_quaternion(L * (t / I1)[:, None])
    body = axis_angle.to_quaternion([0, 0, 1], -Omega * t)
    q = quaternion.multiply(quaternion.multiply(spin, Q0), body)
    assert rotation_distance(r.rotation, q).max() < 1e-12


def test_rotated_axisymmetric_tensor_gives_the_same_motion() -> None:
    """The same top with its axes turned by P: body-frame quantities turn by P too."""
    P = random_quaternions(1, 9)[0]
    w0 = np.array([0.3, 0.4, 1.0])
    plain = rigid_body.simulate([1.0, 1.0, 2.0], Q0, w0, 0.05, 200)
    turned = rigid_body.simulate(
        rotated_tensor([1.0, 1.0, 2.0], P),
        quaternion.multiply(Q0, quaternion.conjugate(P)),
        quaternion.apply(P, w0),
        0.05,
        200,
    )
    np.testing.assert_allclose(turned.omega_body, quaternion.apply(P, plain.omega_body), atol=1e-12)
    np.testing.assert_allclose(turned.momentum, plain.momentum, atol=1e-12)
    q = quaternion.multiply(turned.rotation, P)
    assert rotation_distance(q, plain.rotation).max() < 1e-12


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_spin_about_a_principal_axis_stays_put(axis: int) -> None:
    w0 = np.zeros(3)
    w0[axis] = 2.0
    r = rigid_body.simulate([1.0, 2.0, 3.0], Q0, w0, 0.01, 1000)
    np.testing.assert_array_equal(r.omega_body, np.tile(w0, (1001, 1)))
    turn = axis_angle.rotvec_to_quaternion(w0 * r.time[:, None])
    assert rotation_distance(r.rotation, quaternion.multiply(Q0, turn)).max() < 1e-12


def test_tennis_racket_flip_near_the_intermediate_axis() -> None:
    """Spin almost about the intermediate axis: it turns over and back again, L stays fixed."""
    w0 = np.array([1e-3, 1.0, 1e-3])
    r = rigid_body.simulate([1.0, 2.0, 3.0], quaternion.identity(), w0, 0.01 * period(w0), 3000)
    L = r.momentum
    assert np.abs(L - L[0]).max() / np.linalg.norm(L[0]) < 1e-12
    axis = quaternion.apply(r.rotation, np.array([0.0, 1.0, 0.0]))  # body axis 2 in the world
    along = axis @ (L[0] / np.linalg.norm(L[0]))
    over = int(np.argmax(along < -0.999))  # first turned over after about 20 s
    assert 10 < r.time[over] < 30
    assert (along[over:] > 0.999).any()  # ... and back again
    assert np.abs(r.omega_body[:, 1]).max() == pytest.approx(1.0, abs=1e-3)
    assert r.omega_body[:, 1].min() < -0.999


def test_agrees_with_an_independent_ode_solver() -> None:
    """Euler's equations and q' = ½ q ω by scipy's DOP853 at tight tolerances."""
    moments = np.array([1.0, 2.0, 3.0])
    w0 = np.array([0.3, -0.5, 1.0])

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        w, q = y[:3], y[3:]
        dw = np.cross(moments * w, w) / moments  # I ω' = (I ω) × ω
        return np.concatenate([dw, 0.5 * quaternion.multiply(q, np.r_[0, w])])

    T = 10.0
    sol = solve_ivp(rhs, (0, T), np.r_[w0, Q0], method="DOP853", rtol=1e-13, atol=1e-13)
    n = 2000
    r = rigid_body.simulate(moments, Q0, w0, T / n, n)
    np.testing.assert_allclose(r.omega_body[-1], sol.y[:3, -1], atol=1e-8)
    assert rotation_distance(r.rotation[-1], sol.y[3:, -1]) < 1e-8


@pytest.mark.parametrize(
    ("inertia", "omega"),
    [
        ([1.0, 2.0, 3.0], [0.3, -0.5, 1.0]),
        ([1.0, 2.0, 3.0], [0.01, 1.0, 0.01]),  # near the intermediate axis
        ([1.0, 5.0, 6.0], [1.0, 0.5, 0.2]),
        ([0.1, 1.0, 1.05], [1.0, 1.0, 1.0]),  # a rod
        (rotated_tensor([0.7, 1.3, 1.9], Q0).tolist(), [0.4, 1.0, -0.7]),
    ],
)
def test_conservation_over_10000_steps(inertia: list[float], omega: list[float]) -> None:
    """The issue's targets at dt = 1 % of the rotation period: world L <= 1e-9 relative,
    energy <= 1e-6 relative."""
    r = rigid_body.simulate(inertia, Q0, omega, 0.01 * period(np.array(omega)), 10_000)
    L, E = r.momentum, r.energy
    assert np.linalg.norm(L - L[0], axis=1).max() / np.linalg.norm(L[0]) < 1e-12
    assert np.abs(E / E[0] - 1).max() < 1e-7
    # the momentum reported is I ω turned into the world
    tensor = r.axes.T @ np.diag(r.moments) @ r.axes
    np.testing.assert_allclose(quaternion.apply(r.rotation, r.omega_body @ tensor), L, atol=1e-12)
    np.testing.assert_allclose(quaternion.apply(r.rotation, r.omega_body), r.omega_world,
                               atol=1e-12)  # fmt: skip


def test_energy_error_is_fourth_order() -> None:
    w0 = np.array([0.3, -0.5, 1.0])
    errors = []
    for fraction in (0.08, 0.04):
        r = rigid_body.simulate([1.0, 2.0, 3.0], Q0, w0, fraction * period(w0), int(20 / fraction))
        errors.append(np.abs(r.energy / r.energy[0] - 1).max())
    assert 12 < errors[0] / errors[1] < 20  # 2⁴ = 16


def test_world_frame_omega_and_zero_steps() -> None:
    w_world = np.array([0.5, -0.2, 1.0])
    r = rigid_body.simulate([1.0, 2.0, 3.0], Q0, w_world, 0.1, 0, omega_frame="world")
    assert r.rotation.shape == (1, 4) and r.time.tolist() == [0.0]
    np.testing.assert_allclose(r.omega_world[0], w_world, atol=1e-15)
    np.testing.assert_allclose(quaternion.apply(Q0, r.omega_body[0]), w_world, atol=1e-15)


def test_at_rest() -> None:
    r = rigid_body.simulate([1.0, 2.0, 3.0], Q0, [0, 0, 0], 0.1, 10)
    assert rotation_distance(r.rotation, Q0).max() == 0
    assert not r.energy.any() and not r.momentum.any()
