"""Property tests: round trips, orthonormality, unit norm, conventions, composition laws."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from service.core import axis_angle, euler, matrix, quaternion
from service.core.errors import ZeroNormError

from ..helpers import rotation_distance
from ..strategies import euler_angles, frames, points, quaternions, sequences, vectors_conventions

TOL = 1e-12


@given(quaternions(), vectors_conventions)
def test_matrix_round_trip_and_orthonormality(q: np.ndarray, vectors: str) -> None:
    R = matrix.from_quaternion(q, vectors=vectors)  # type: ignore[arg-type]
    assert matrix.orthogonality_error(R) < TOL
    assert abs(np.linalg.det(R) - 1) < TOL
    assert rotation_distance(matrix.to_quaternion(R, vectors=vectors), q) < TOL  # type: ignore[arg-type]


def hamilton(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The Hamilton product, written out: (a₀b₀ − a·b; a₀b + b₀a + a × b)."""
    vector = a[0] * b[1:] + b[0] * a[1:] + np.cross(a[1:], b[1:])
    return np.concatenate([[a[0] * b[0] - a[1:] @ b[1:]], vector])


@given(quaternions(), points())
def test_row_and_column_matrices_rotate_as_their_conventions_say(
    q: np.ndarray, p: np.ndarray
) -> None:
    """v' = v M for the row matrix and v' = M v for the column one, each checked against the
    quaternion sandwich q v q̄ written out here (not the code's own transpose)."""
    u = quaternion.normalize(q)
    w, x, y, z = u
    pure = [np.concatenate([[0.0], v]) for v in p.reshape(-1, 3)]
    conjugate = np.array([w, -x, -y, -z])
    expected = np.array([hamilton(hamilton(u, v), conjugate)[1:] for v in pure])
    flat = p.reshape(-1, 3)
    row = matrix.from_quaternion(u, vectors="row")
    column = matrix.from_quaternion(u, vectors="column")
    scale = 1 + np.abs(flat).max(initial=0)
    np.testing.assert_allclose(flat @ row, expected, atol=1e-13 * scale)
    np.testing.assert_allclose((column @ flat.T).T, expected, atol=1e-13 * scale)


@given(quaternions(), sequences, frames)
def test_euler_round_trip(q: np.ndarray, sequence: str, frame: str) -> None:
    angles, _ = euler.from_quaternion(q, sequence, frame)  # type: ignore[arg-type]
    back = euler.to_quaternion(angles, sequence, frame)  # type: ignore[arg-type]
    # inside the gimbal-lock band the zeroed third angle costs up to 2e-7 rad (documented)
    _, locked = euler.from_quaternion(q, sequence, frame)  # type: ignore[arg-type]
    assert rotation_distance(back, q) < (2 * euler.GIMBAL_LOCK_TOLERANCE if locked else TOL)


@given(euler_angles(), sequences, frames)
def test_euler_angles_reproduce_their_rotation(a: np.ndarray, sequence: str, frame: str) -> None:
    q = euler.to_quaternion(a, sequence, frame)  # type: ignore[arg-type]
    assert abs(np.linalg.norm(q) - 1) < TOL
    angles, locked = euler.from_quaternion(q, sequence, frame)  # type: ignore[arg-type]
    assert np.all(np.isfinite(angles))
    back = euler.to_quaternion(angles, sequence, frame)  # type: ignore[arg-type]
    assert rotation_distance(back, q) < (2 * euler.GIMBAL_LOCK_TOLERANCE if locked else TOL)
    lo = -np.pi / 2 if sequence[0] != sequence[2] else 0.0
    assert lo - TOL <= angles[1] <= lo + np.pi + TOL


@given(quaternions())
def test_rotation_vector_and_axis_angle_round_trips(q: np.ndarray) -> None:
    rv = axis_angle.quaternion_to_rotvec(q)
    assert np.linalg.norm(rv) <= np.pi + TOL
    assert rotation_distance(axis_angle.rotvec_to_quaternion(rv), q) < TOL
    axis, angle = axis_angle.from_quaternion(q)
    assert abs(np.linalg.norm(axis) - 1) < TOL
    assert 0 <= angle <= np.pi
    assert rotation_distance(axis_angle.to_quaternion(axis, angle), q) < TOL


@given(st.lists(st.floats(-1e300, 1e300, allow_nan=False, allow_subnormal=True), min_size=4,
                max_size=4))  # fmt: skip
def test_normalize_gives_unit_norm_or_rejects_zero(values: list[float]) -> None:
    q = np.array(values)
    if np.max(np.abs(q)) < np.finfo(float).tiny:
        with pytest.raises(ZeroNormError):
            quaternion.normalize(q)
    else:
        assert abs(np.linalg.norm(quaternion.normalize(q)) - 1) < 1e-15


@given(quaternions(), quaternions(), quaternions())
def test_composition_is_associative(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> None:
    left = quaternion.compose(np.stack([quaternion.compose(np.stack([a, b])), c]))
    right = quaternion.compose(np.stack([a, quaternion.compose(np.stack([b, c]))]))
    assert rotation_distance(left, right) < TOL
    assert rotation_distance(quaternion.compose(np.stack([a, b, c])), left) < TOL


@given(quaternions(), quaternions(), points())
def test_compose_applies_first_rotation_first(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> None:
    both = quaternion.compose(np.stack([a, b]))
    np.testing.assert_allclose(
        quaternion.apply(both, p), quaternion.apply(b, quaternion.apply(a, p)), atol=1e-9
    )
    body = quaternion.compose(np.stack([a, b]), frame="body")
    assert rotation_distance(body, quaternion.compose(np.stack([b, a]))) < TOL


@given(quaternions())
def test_compose_with_inverse_is_identity(q: np.ndarray) -> None:
    ident = quaternion.compose(np.stack([q, quaternion.inverse(q)]))
    assert rotation_distance(ident, quaternion.identity()) < TOL
    assert quaternion.angle_between(q, q) < TOL


@given(quaternions(), quaternions())
def test_relative_rotation_carries_start_to_end(a: np.ndarray, b: np.ndarray) -> None:
    world = quaternion.relative(a, b)
    assert rotation_distance(quaternion.multiply(world, a), b) < TOL
    body = quaternion.relative(a, b, "body")
    assert rotation_distance(quaternion.multiply(a, body), b) < TOL
    _, angle = axis_angle.from_quaternion(world)
    assert abs(angle - quaternion.angle_between(a, b)) < 1e-9
