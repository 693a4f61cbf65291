"""Fixed special cases and the domain errors of the core."""

from __future__ import annotations

import numpy as np
import pytest

from service.core import axis_angle, euler, matrix, quaternion
from service.core.errors import (
    ImproperRotationError,
    InvalidSequenceError,
    NonFiniteError,
    NotOrthogonalError,
    RotationError,
    ShapeError,
    SingularMatrixError,
    ZeroNormError,
)

from ..helpers import rotation_distance


def test_identity_in_every_form() -> None:
    q = quaternion.identity()
    np.testing.assert_array_equal(matrix.from_quaternion(q, vectors="row"), np.eye(3))
    axis, angle = axis_angle.from_quaternion(q)
    np.testing.assert_array_equal(axis, axis_angle.IDENTITY_AXIS)
    assert angle == 0
    np.testing.assert_array_equal(axis_angle.quaternion_to_rotvec(q), [0, 0, 0])
    for sequence in euler.SEQUENCES:
        angles, locked = euler.from_quaternion(q, sequence, "extrinsic")
        assert rotation_distance(euler.to_quaternion(angles, sequence, "extrinsic"), q) == 0
        assert bool(locked) == (sequence[0] == sequence[2])  # proper Euler: middle angle 0


@pytest.mark.parametrize("axis", range(3))
def test_half_turns_about_each_axis(axis: int) -> None:
    e = np.eye(3)[axis]
    for sign in (1, -1):
        # cos(π/2) is 6e-17, not 0: this is a turn of π − 1e-16 about sign·e
        q = axis_angle.to_quaternion(sign * e, np.pi)
        assert rotation_distance(q, np.concatenate([[0], e])) < 1e-15
        got_axis, angle = axis_angle.from_quaternion(q)
        np.testing.assert_allclose(got_axis, sign * e, atol=1e-16)
        assert angle == pytest.approx(np.pi, abs=1e-15)
        np.testing.assert_allclose(axis_angle.quaternion_to_rotvec(q), sign * np.pi * e, atol=1e-15)
        R = matrix.from_quaternion(q, vectors="column")
        np.testing.assert_allclose(R, 2 * np.outer(e, e) - np.eye(3), atol=1e-15)
        assert rotation_distance(matrix.to_quaternion(R, vectors="column"), q) < 1e-15
    exact = np.concatenate([[0.0], -e])  # an exact half turn: the sign rule picks +e
    np.testing.assert_array_equal(quaternion.canonical(exact), np.concatenate([[0.0], e]))
    np.testing.assert_array_equal(axis_angle.from_quaternion(exact)[0], e)


@pytest.mark.parametrize("theta", [1e-300, 1e-150, 1e-12, 1e-6, 9.99e-4, 1.001e-3])
def test_tiny_rotation_vectors_keep_relative_precision(theta: float) -> None:
    rv = theta * np.array([0.6, 0.0, 0.8])
    q = axis_angle.rotvec_to_quaternion(rv)
    np.testing.assert_allclose(axis_angle.quaternion_to_rotvec(q), rv, rtol=1e-14, atol=0)
    axis, angle = axis_angle.from_quaternion(q)
    np.testing.assert_allclose(axis, [0.6, 0.0, 0.8], rtol=1e-14)
    assert angle == pytest.approx(theta, rel=1e-14)


def test_antipodal_quaternions_are_one_rotation() -> None:
    q = quaternion.normalize([0.3, -0.5, 0.1, 0.8])
    np.testing.assert_allclose(
        matrix.from_quaternion(q, vectors="row"), matrix.from_quaternion(-q, vectors="row"), atol=0
    )
    np.testing.assert_array_equal(quaternion.canonical(-q), quaternion.canonical(q))
    assert quaternion.angle_between(q, -q) == 0


def test_canonical_sign_tie_breaks_when_w_is_zero() -> None:
    q = np.array([[0.0, -1, 0, 0], [0.0, 0, -1, 0], [0.0, 0, 0, -1], [-0.0, 0, 0.6, -0.8]])
    out = quaternion.canonical(q)
    np.testing.assert_array_equal(out[:, 1:], [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0.6, -0.8]])


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1e200, 1e300])
def test_normalize_is_safe_for_huge_and_tiny_lengths(scale: float) -> None:
    q = quaternion.normalize(scale * np.array([1.0, 2.0, 2.0, 4.0]))
    np.testing.assert_allclose(q, np.array([1, 2, 2, 4]) / 5, rtol=1e-15)


@pytest.mark.parametrize("q", [[0, 0, 0, 0], [5e-324, 0, 0, 0], [1e-310, -1e-310, 0, 0]])
def test_zero_and_subnormal_quaternions_are_rejected(q: list[float]) -> None:
    with pytest.raises(ZeroNormError) as info:
        quaternion.normalize(q)
    assert info.value.field == "quaternion"


def test_errors_report_the_first_bad_batch_item() -> None:
    batch = np.array([[1.0, 0, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]])
    with pytest.raises(ZeroNormError) as info:
        quaternion.normalize(batch)
    assert info.value.index == (2,)
    assert "(item 2)" in str(info.value)
    with pytest.raises(NonFiniteError) as nan_info:
        quaternion.normalize([[1, 0, 0, 0], [np.nan, 0, 0, 0]])
    assert nan_info.value.index == (1,)
    with pytest.raises(ShapeError):
        quaternion.normalize([1, 0, 0])
    with pytest.raises(ZeroNormError) as axis_info:
        axis_angle.to_quaternion([[0, 0, 1], [0, 0, 0]], [1.0, 2.0])
    assert (axis_info.value.field, axis_info.value.index) == ("axis", (1,))
    assert issubclass(ZeroNormError, RotationError) and issubclass(RotationError, ValueError)


def test_matrix_validation() -> None:
    R = matrix.from_quaternion(quaternion.normalize([0.9, 0.1, -0.3, 0.2]), vectors="row")
    np.testing.assert_array_equal(matrix.check(R), R)
    assert matrix.check(R + 3e-7).shape == (3, 3)  # inside the 1e-6 tolerance
    with pytest.raises(NotOrthogonalError, match="orthonormalize"):
        matrix.check(R * 1.01)
    fixed = matrix.check(R * 1.01 + 1e-3, orthonormalize=True)
    assert matrix.orthogonality_error(fixed) < 1e-15
    assert abs(np.linalg.det(fixed) - 1) < 1e-15
    for M, error in [
        (np.diag([1.0, 1.0, -1.0]), ImproperRotationError),
        (R @ np.diag([-1.0, 1.0, 1.0]), ImproperRotationError),
        (np.zeros((3, 3)), SingularMatrixError),
        (np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 0]]), SingularMatrixError),
        (np.array([[1.0, 0, 0], [1, 0, 0], [0, 0, 1]]), SingularMatrixError),
    ]:
        for orthonormalize in (False, True):
            with pytest.raises(error):
                matrix.check(M, orthonormalize=orthonormalize)
    with pytest.raises(NonFiniteError):
        matrix.check(np.full((3, 3), np.inf))
    with pytest.raises(ShapeError):
        matrix.check(np.eye(4))
    batch = np.stack([np.eye(3), np.eye(3), np.diag([1.0, -1, 1])])
    with pytest.raises(ImproperRotationError) as info:
        matrix.check(batch)
    assert info.value.index == (2,)


@pytest.mark.parametrize(
    ("sequence", "frame"),
    [
        ("xxy", "extrinsic"),
        ("XYZ", "extrinsic"),
        ("xy", "intrinsic"),
        ("abc", "extrinsic"),
        ("xyz", "fixed"),
    ],
)
def test_invalid_sequences(sequence: str, frame: str) -> None:
    with pytest.raises(InvalidSequenceError):
        euler.to_quaternion([0, 0, 0], sequence, frame)  # type: ignore[arg-type]
    with pytest.raises(InvalidSequenceError):
        euler.from_quaternion(quaternion.identity(), sequence, frame)  # type: ignore[arg-type]


@pytest.mark.parametrize("sign", [1, -1])
def test_cardan_gimbal_lock_is_flagged_and_third_angle_zeroed(sign: int) -> None:
    q = euler.cardan_to_quaternion([0.3, sign * np.pi / 2, 0.5])
    angles, locked = euler.quaternion_to_cardan(q)
    assert locked
    assert angles[2] == 0
    assert angles[1] == pytest.approx(sign * np.pi / 2, abs=1e-15)
    assert rotation_distance(euler.cardan_to_quaternion(angles), q) < 1e-15
    near = euler.cardan_to_quaternion([0.3, sign * (np.pi / 2 - 1e-6), 0.5])
    angles, locked = euler.quaternion_to_cardan(near)
    assert not locked
    assert rotation_distance(euler.cardan_to_quaternion(angles), near) < 1e-15


def test_extrinsic_and_intrinsic_are_reversed_sequences() -> None:
    a = np.array([0.1, -0.7, 2.0])
    np.testing.assert_allclose(
        euler.to_quaternion(a, "xyz", "intrinsic"), euler.to_quaternion(a[::-1], "zyx", "extrinsic")
    )


def test_compose_needs_a_rotation() -> None:
    with pytest.raises(ValueError, match="at least one"):
        quaternion.compose(np.zeros((0, 4)))


QUARTER_TURNS = [
    np.array(q, dtype=float) / np.linalg.norm(q)
    for q in ([1, 1, 0, 0], [1, 0, 1, 0], [1, 0, 0, 1], [1, -1, 0, 0], [1, 0, -1, 0],
              [1, 0, 0, -1], [0, 1, 1, 0], [0, 1, 0, 1], [0, 0, 1, 1])
]  # fmt: skip


@pytest.mark.parametrize("q", QUARTER_TURNS)
def test_axis_aligned_quarter_turns_give_exact_zeros(q: np.ndarray) -> None:
    """Quarter turns about an axis (and half turns about a diagonal) given as normalised
    quaternions: every entry that is 0 in exact arithmetic is exactly 0, batched and scalar
    alike, as with scipy's formula (w² + x² − y² − z² diagonals); the rest within 2 ulp of ±1."""
    from scipy.spatial.transform import Rotation

    from service.core import single

    expected = Rotation.from_quat(q[[1, 2, 3, 0]]).as_matrix()
    zero = np.abs(expected) < 0.5
    for R in (matrix.from_quaternion(q, vectors="column"),
              np.array(single.to_matrix((q[0], q[1], q[2], q[3])))):  # fmt: skip
        assert np.all(R[zero] == 0), R
        np.testing.assert_allclose(R, np.round(expected), rtol=0, atol=4.5e-16)
