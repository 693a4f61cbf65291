"""The design document's own formulas and worked example (docs/conventions.md §§3, 5, 7)."""

from __future__ import annotations

import numpy as np
import pytest

from service.core import axis_angle, euler, matrix, quaternion

PI = np.pi


def rx(t: float) -> np.ndarray:  # equation (4), row convention, as printed
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0], [0, c, s], [0, -s, c]])


def ry(t: float) -> np.ndarray:  # equation (5)
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])


def rz(t: float) -> np.ndarray:  # equation (6)
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])


def radtomat(r: float, v: list[float]) -> np.ndarray:
    """Transcription of the document's R function `radtomat` (source code 2), 1-based -> 0-based."""
    sr, cr = np.sin(r), np.cos(r)
    arm = np.zeros((3, 3))
    arm[0, 0] = v[0] ** 2 * (1 - cr) + cr
    arm[1, 0] = v[0] * v[1] * (1 - cr) - v[2] * sr
    arm[2, 0] = v[0] * v[2] * (1 - cr) + v[1] * sr
    arm[0, 1] = v[0] * v[1] * (1 - cr) + v[2] * sr
    arm[1, 1] = v[1] ** 2 * (1 - cr) + cr
    arm[2, 1] = v[1] * v[2] * (1 - cr) - v[0] * sr
    arm[0, 2] = v[0] * v[2] * (1 - cr) - v[1] * sr
    arm[1, 2] = v[1] * v[2] * (1 - cr) + v[0] * sr
    arm[2, 2] = v[2] ** 2 * (1 - cr) + cr
    return arm


def expected_figure_1() -> np.ndarray:
    """The 21 points of figure 1 in closed form: (1,0,0) -> (0,1,0) -> (-1,0,0) in the XY plane,
    then (-1,0,0) -> (0,0,1) -> (1,0,0) in the XZ plane (left-screw turns, row vectors)."""
    k = np.arange(11)
    first = np.stack([np.cos(k * PI / 10), np.sin(k * PI / 10), 0 * k], axis=1)
    # about +y, v Ry: x' = x cos t + z sin t, z' = -x sin t + z cos t; from (-1, 0, 0)
    second = np.stack([-np.cos(k * PI / 10), 0 * k, np.sin(k * PI / 10)], axis=1)
    return np.concatenate([first, second[1:]])


def test_cardan_row_matrix_is_rx_ry_rz_as_printed() -> None:
    rng = np.random.default_rng(7)
    for ax, ay, az in rng.uniform(-PI, PI, size=(200, 3)):
        q = euler.cardan_to_quaternion([ax, ay, az])
        R = matrix.from_quaternion(q, vectors="row")
        np.testing.assert_allclose(R, rx(ax) @ ry(ay) @ rz(az), rtol=0, atol=1e-15)
        # equation (9): the column form is Rzᵀ Ryᵀ Rxᵀ
        C = matrix.from_quaternion(q, vectors="column")
        np.testing.assert_allclose(C, rz(az).T @ ry(ay).T @ rx(ax).T, rtol=0, atol=1e-15)


def test_axis_angle_matrix_is_radtomat_not_the_misprinted_eq_26() -> None:
    rng = np.random.default_rng(8)
    axes = rng.normal(size=(300, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = rng.uniform(-2 * PI, 2 * PI, size=300)
    direct = axis_angle.to_matrix(axes, angles, vectors="row")
    via_hub = matrix.from_quaternion(axis_angle.to_quaternion(axes, angles), vectors="row")
    for n in range(300):
        expected = radtomat(angles[n], list(axes[n]))
        np.testing.assert_allclose(direct[n], expected, rtol=0, atol=1e-15)
        np.testing.assert_allclose(via_hub[n], expected, rtol=0, atol=4e-15)
    # The printed eq. (26) has +ys at [0][2]: it differs from radtomat wherever y sin θ != 0.
    x, y, z = axes[0]
    c, s = np.cos(angles[0]), np.sin(angles[0])
    misprint = x * z * (1 - c) + y * s
    assert abs(direct[0, 0, 2] - misprint) > 1e-3


def test_quaternion_of_axis_angle_uses_cos_half_first_not_the_misprint() -> None:
    # eqs (23)-(24) print (sin θ/2; n cos θ/2); radtoqu and the corrected text use (cos; n sin)
    q = axis_angle.to_quaternion([0, 0, 1], PI / 3)
    np.testing.assert_allclose(q, [np.cos(PI / 6), 0, 0, np.sin(PI / 6)], atol=1e-16)


def run_document_program(method: str) -> np.ndarray:
    """Source code 1 (quaternions, rollqu) or 2 (matrices, v %*% M): 10 x pi/10 about Z, then
    10 x pi/10 about Y, recording every point."""
    points = [np.array([1.0, 0.0, 0.0])]
    for axis in ([0, 0, 1], [0, 1, 0]):
        q = axis_angle.to_quaternion(axis, PI / 10)
        M = axis_angle.to_matrix(axis, PI / 10, vectors="row")
        for _ in range(10):
            v = points[-1]
            if method == "quaternion":  # rollqu: q (0; v) q̄
                pure = np.concatenate([[0.0], v])
                v = quaternion.multiply(quaternion.multiply(q, pure), quaternion.conjugate(q))[1:]
            else:
                v = v @ M
            points.append(v)
    return np.array(points)


@pytest.mark.parametrize("method", ["quaternion", "matrix"])
def test_figure_1_worked_example(method: str) -> None:
    points = run_document_program(method)
    assert points.shape == (21, 3)
    np.testing.assert_allclose(points, expected_figure_1(), rtol=0, atol=1e-12)
    np.testing.assert_allclose(points[1], [np.cos(PI / 10), np.sin(PI / 10), 0], atol=1e-15)
    np.testing.assert_allclose(points[15], [0, 0, 1], atol=1e-15)


def test_figure_1_quaternion_and_matrix_paths_agree() -> None:
    diff = np.abs(run_document_program("quaternion") - run_document_program("matrix")).max()
    assert diff < 1e-14
