"""Step programs, the motion samples and angular-velocity integration (docs/conventions.md
§§5, 7, 8)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from service.core import axis_angle, euler, matrix, motion, quaternion
from service.core.errors import ZeroNormError

from ..helpers import from_scipy, random_quaternions, rotation_distance, to_scipy
from .test_document import expected_figure_1, radtomat, run_document_program

PI = np.pi
FIGURE_1 = ([[1.0, 0.0, 0.0]], [[0, 0, PI / 10], [0, PI / 10, 0]], [10, 10], [False, False])


@pytest.mark.parametrize("method", ["quaternion", "matrix"])
def test_figure_1(method: motion.Method) -> None:
    frames = motion.trajectory(*FIGURE_1, method=method)
    assert frames.shape == (21, 1, 3)
    np.testing.assert_allclose(frames[:, 0], expected_figure_1(), rtol=0, atol=1e-15)
    # the document's own step-by-step programs agree with the closed form
    np.testing.assert_allclose(frames[:, 0], run_document_program(method), rtol=0, atol=1e-14)


def test_figure_1_methods_agree() -> None:
    a = motion.trajectory(*FIGURE_1, method="quaternion")
    b = motion.trajectory(*FIGURE_1, method="matrix")
    assert np.abs(a - b).max() < 1e-15


steps = st.lists(
    st.tuples(
        st.lists(st.floats(-4, 4), min_size=3, max_size=3),
        st.integers(0, 4),
        st.booleans(),
    ),
    min_size=1,
    max_size=6,
)


@given(steps)
def test_program_equals_applying_one_turn_at_a_time(
    program: list[tuple[list[float], int, bool]],
) -> None:
    rotvecs = np.array([p[0] for p in program])
    repeats = [p[1] for p in program]
    body = [p[2] for p in program]
    start = random_quaternions(1, len(program))[0]
    expected = [to_scipy(start)]
    for r, k, own in program:
        turn = Rotation.from_rotvec(r)
        for _ in range(k):  # scipy: a * b applies b first
            expected.append(expected[-1] * turn if own else turn * expected[-1])
    q = motion.program(rotvecs, repeats, body, start=start)
    assert q.shape == (1 + sum(repeats), 4)
    want = np.array([from_scipy(e) for e in expected])
    assert rotation_distance(q, want).max() < 1e-12
    M = motion.program(rotvecs, repeats, body, start=start, method="matrix")
    np.testing.assert_allclose(M, matrix.from_quaternion(want, vectors="row"), atol=1e-12)


def test_cumulative_matches_a_sequential_product() -> None:
    q = random_quaternions(37, 1)
    for frame in ("world", "body"):
        out = motion.cumulative(q, quaternion.multiply, frame)
        acc = q[0]
        for i in range(1, 37):
            pair = (q[i], acc) if frame == "world" else (acc, q[i])
            acc = quaternion.multiply(*pair)
            assert rotation_distance(out[i], acc) < 1e-14
        assert rotation_distance(out[-1], quaternion.compose(q, frame)) < 1e-14


def test_repetition_does_not_accumulate_error() -> None:
    # 100,000 turns of 2π/100,000 come back to the start as exactly as one full turn does
    frames = motion.trajectory([[1.0, 2.0, 3.0]], [[0.6, 0.0, 0.8 * 2 * PI / 1e5]], [100_000],
                               [False], method="quaternion")  # fmt: skip
    axis = np.array([0.6, 0, 0.8 * 2 * PI / 1e5])
    assert frames.shape == (100_001, 1, 3)
    np.testing.assert_allclose(frames[-1, 0], Rotation.from_rotvec(axis * 1e5).apply([1, 2, 3]),
                               atol=1e-13)  # fmt: skip


def test_zero_turns_and_zero_repeats() -> None:
    q = motion.program([[0, 0, 0], [1, 2, 3]], [3, 0], [False, True])
    np.testing.assert_allclose(q, np.tile([1.0, 0, 0, 0], (4, 1)), atol=0)
    M = motion.program([[0, 0, 0]], [2], [False], method="matrix")
    np.testing.assert_allclose(M, np.tile(np.eye(3), (3, 1, 1)), atol=0)


@pytest.mark.parametrize("frame", ["world", "body"])
def test_integrate_constant_omega_is_one_rotation_by_omega_t(frame: quaternion.Frame) -> None:
    q0 = random_quaternions(1, 4)[0]
    omega, dt, n = np.array([0.3, -1.1, 2.0]), 0.013, 1000
    q = motion.integrate(q0, [omega], [n], dt, frame)
    assert q.shape == (n + 1, 4)
    t = np.arange(n + 1) * dt
    turn = Rotation.from_rotvec(omega * t[:, None])
    expected = turn * to_scipy(q0) if frame == "world" else to_scipy(q0) * turn
    assert rotation_distance(q, from_scipy(expected)).max() < 1e-13
    # the step is the document's axis-angle matrix with angle |ω| dt
    step = matrix.from_quaternion(quaternion.relative(q[0], q[1], frame), vectors="row")
    w = float(np.linalg.norm(omega))
    np.testing.assert_allclose(step, radtomat(w * dt, list(omega / w)), atol=1e-15)


def test_integrate_piecewise_constant() -> None:
    omegas, steps, dt = [[0, 0, 1.0], [2.0, 0, 0], [0, 0, 0]], [5, 3, 2], 0.1
    q = motion.integrate(quaternion.identity(), omegas, steps, dt, "body")
    assert q.shape == (11, 4)
    expected = Rotation.from_rotvec([0, 0, 0.5]) * Rotation.from_rotvec([0.6, 0, 0])
    assert rotation_distance(q[8], from_scipy(expected)) < 1e-15
    assert rotation_distance(q[10], q[8]) == 0


def test_sample_1_closed_form() -> None:
    # Sample1.cpp: pos += (-v sin ψ, 0, -v cos ψ), then ψ += r; rotation = Cardan (0, ψ, 0)
    v, r, n = 1.0, 0.05, 200
    positions, q = motion.drive([0, 0, 0], quaternion.identity(), [0, 0, -1], v, [0, r, 0], n,
                                "world")  # fmt: skip
    psi = np.arange(n + 1) * r
    step = np.stack([-v * np.sin(psi), 0 * psi, -v * np.cos(psi)], axis=1)
    expected = np.concatenate([np.zeros((1, 3)), np.cumsum(step[:-1], axis=0)])
    np.testing.assert_allclose(positions, expected, rtol=0, atol=1e-12)
    angles = np.stack([0 * psi, psi, 0 * psi], axis=1)
    assert rotation_distance(q, euler.cardan_to_quaternion(angles)).max() < 1e-13


@pytest.mark.parametrize("frame", ["world", "body"])
def test_sample_2_with_a_fixed_axis(frame: quaternion.Frame) -> None:
    """Sample2.cpp step by step with 4x4 row matrices, from a non-trivial start."""
    axis, rot, speed, n = np.array([1.0, 2.0, 2.0]) / 3, 0.05, 10.0, 50
    q0 = euler.cardan_to_quaternion([0.3, -0.2, 0.7])
    p0 = np.array([1.0, -2.0, 3.0])
    M = np.eye(4)
    M[:3, :3] = matrix.from_quaternion(q0, vectors="row")
    M[3, :3] = pos = p0
    expected = [M.copy()]
    turn = np.eye(4)
    turn[:3, :3] = radtomat(rot, list(axis))  # MGetRotAxis
    for _ in range(n):
        forward = np.array([0.0, 0.0, -1.0]) @ M[:3, :3]  # VTransformSR
        pos = pos + speed * forward / np.linalg.norm(forward)
        M = M @ turn if frame == "world" else turn @ M  # mmultiple(tempM, Matr)
        M[3, :3] = pos
        expected.append(M.copy())
    positions, q = motion.drive(p0, q0, [0, 0, -1], speed, axis * rot, n, frame)
    got = motion.model_matrix(q, positions, vectors="row")
    np.testing.assert_allclose(got, np.array(expected), rtol=0, atol=1e-12)
    column = motion.model_matrix(q, positions, vectors="column")
    np.testing.assert_allclose(column, np.swapaxes(got, -1, -2), atol=0)


def test_drive_normalises_forward_and_rejects_zero() -> None:
    a, _ = motion.drive([0, 0, 0], quaternion.identity(), [0, 0, -5], 2, [0, 0.1, 0], 3, "body")
    b, _ = motion.drive([0, 0, 0], quaternion.identity(), [0, 0, -1], 2, [0, 0.1, 0], 3, "body")
    np.testing.assert_allclose(a, b, atol=1e-15)
    with pytest.raises(ZeroNormError) as info:
        motion.drive([0, 0, 0], quaternion.identity(), [0, 0, 0], 1, [0, 0, 0], 3, "world")
    assert info.value.field == "forward"


def test_model_matrix_layout() -> None:
    q = axis_angle.to_quaternion([0, 0, 1], PI / 2)
    M = motion.model_matrix(q, np.array([1.0, 2.0, 3.0]), vectors="row")
    np.testing.assert_allclose(M[3], [1, 2, 3, 1])
    np.testing.assert_allclose(M[:3, 3], [0, 0, 0])
    np.testing.assert_allclose(np.array([1.0, 0, 0, 1]) @ M, [1, 3, 3, 1], atol=1e-15)
