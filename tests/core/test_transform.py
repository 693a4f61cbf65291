"""4x4 transforms: M = MS MR MP, decomposition round trips and policy, apply, inverse, chain."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from service.core import axes, axis_angle, matrix, quaternion, transform
from service.core.errors import NotAffineError, ReflectionError, ShearError, SingularMatrixError

from ..helpers import mirror_points, mirror_quaternion, random_quaternions, rotation_distance
from ..strategies import points, quaternions, vectors_conventions

magnitudes = st.floats(min_value=1e-3, max_value=1e3)
scales = st.lists(magnitudes, min_size=3, max_size=3).map(np.array)
translations = st.lists(st.floats(min_value=-1e3, max_value=1e3), min_size=3, max_size=3).map(
    np.array
)


def test_layout_is_the_documents() -> None:
    """(x' y' z' 1) = (x y z 1) MS MR MP with the translation in m[3][0..2] (DX Library)."""
    q = axis_angle.to_quaternion([0, 0, 1], np.pi / 2)
    s, t = np.array([2.0, 3.0, 4.0]), np.array([10.0, 20.0, 30.0])
    M = transform.from_parts(s, q, t, vectors="row")
    MS = np.diag([*s, 1.0])
    MR = np.eye(4)
    MR[:3, :3] = matrix.from_quaternion(q, vectors="row")
    MP = np.eye(4)
    MP[3, :3] = t
    np.testing.assert_allclose(M, MS @ MR @ MP, atol=1e-15)
    np.testing.assert_array_equal(M[3], [10, 20, 30, 1])
    np.testing.assert_array_equal(M[:, 3], [0, 0, 0, 1])
    np.testing.assert_array_equal(transform.from_parts(s, q, t, vectors="column"), M.T)


@given(scales, quaternions(), translations, vectors_conventions, points())
def test_apply_is_scale_then_rotate_then_translate(
    s: np.ndarray, q: np.ndarray, t: np.ndarray, vectors: str, p: np.ndarray
) -> None:
    M = transform.from_parts(s, q, t, vectors=vectors)  # type: ignore[arg-type]
    expected = quaternion.apply(q, p * s) + t
    out = transform.apply(M, p, vectors=vectors)  # type: ignore[arg-type]
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-9 * max(1.0, np.abs(expected).max()))
    homogeneous = np.c_[p, np.ones(len(p))]
    explicit = homogeneous @ M if vectors == "row" else (M @ homogeneous.T).T
    np.testing.assert_allclose(
        out, explicit[:, :3], rtol=0, atol=1e-9 * max(1.0, np.abs(out).max())
    )


@given(scales, quaternions(), translations, vectors_conventions)
def test_decompose_inverts_compose(
    s: np.ndarray, q: np.ndarray, t: np.ndarray, vectors: str
) -> None:
    M = transform.from_parts(s, q, t, vectors=vectors)  # type: ignore[arg-type]
    s2, q2, t2 = transform.to_parts(M, vectors=vectors)  # type: ignore[arg-type]
    np.testing.assert_allclose(s2, s, rtol=1e-13)
    assert rotation_distance(q2, q) < 1e-12
    np.testing.assert_array_equal(t2, t)


@given(scales, quaternions(), translations, st.sampled_from("xyz"))
def test_reflections_are_reported_on_the_named_axis(
    s: np.ndarray, q: np.ndarray, t: np.ndarray, axis: str
) -> None:
    flip = np.where(np.arange(3) == "xyz".index(axis), -1.0, 1.0)
    M = transform.from_parts(s * flip, q, t, vectors="row")
    with pytest.raises(ReflectionError):
        transform.to_parts(M, vectors="row")
    s2, q2, t2 = transform.to_parts(M, vectors="row", reflection=f"negate_{axis}")  # type: ignore[arg-type]
    np.testing.assert_allclose(s2, s * flip, rtol=1e-13)
    np.testing.assert_array_equal(t2, t)
    assert rotation_distance(q2, q) < 1e-12
    # another axis named: a different but equally exact split (never a wrong rotation)
    other = "xyz"[("xyz".index(axis) + 1) % 3]
    s3, q3, t3 = transform.to_parts(M, vectors="row", reflection=f"negate_{other}")  # type: ignore[arg-type]
    assert np.sum(s3 < 0) == 1
    np.testing.assert_allclose(transform.from_parts(s3, q3, t3, vectors="row"), M,
                               atol=1e-12 * np.abs(M).max())  # fmt: skip


def test_decompose_batch_and_row_column_transposition() -> None:
    rng = np.random.default_rng(1)
    q = random_quaternions(100, 2)
    s = rng.uniform(0.01, 100, size=(100, 3))
    t = rng.normal(size=(100, 3)) * 50
    row = transform.from_parts(s, q, t, vectors="row")
    column = transform.from_parts(s, q, t, vectors="column")
    np.testing.assert_array_equal(np.swapaxes(row, -1, -2), column)
    for M, vectors in ((row, "row"), (column, "column")):
        s2, q2, t2 = transform.to_parts(M, vectors=vectors)  # type: ignore[arg-type]
        np.testing.assert_allclose(s2, s, rtol=1e-13)
        assert rotation_distance(q2, q).max() < 1e-12
        np.testing.assert_array_equal(t2, t)


@pytest.mark.parametrize(
    ("M", "error"),
    [
        ([[1, 0, 0, 0.1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], NotAffineError),
        ([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 2]], NotAffineError),
        ([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 0], [1, 2, 3, 1]], SingularMatrixError),
        ([[1, 0, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], SingularMatrixError),
        ([[1, 0.2, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], ShearError),
        ([[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], ReflectionError),
    ],
)
def test_decompose_rejects(M: list[list[float]], error: type[Exception]) -> None:
    with pytest.raises(error) as info:
        transform.to_parts(M, vectors="row")
    assert info.value.field == "matrix"  # type: ignore[attr-defined]


def test_affine_tolerance_and_projective_in_column_convention() -> None:
    M = np.eye(4)
    M[0, 3] = 1e-9  # float32-level noise in the last column is accepted, and dropped
    np.testing.assert_array_equal(transform.check(M, vectors="row")[3], [0, 0, 0, 1])
    with pytest.raises(NotAffineError, match="last row"):
        transform.check(M.T * 2, vectors="column")
    with pytest.raises(NotAffineError) as info:
        transform.apply(np.stack([np.eye(4), M * 2]), np.zeros((2, 3)), vectors="row")
    assert info.value.index == (1,)


@given(scales, quaternions(), translations, vectors_conventions, points())
def test_inverse_undoes_the_transform(
    s: np.ndarray, q: np.ndarray, t: np.ndarray, vectors: str, p: np.ndarray
) -> None:
    M = transform.from_parts(s, q, t, vectors=vectors)  # type: ignore[arg-type]
    Mi = transform.inverse(M, vectors=vectors)  # type: ignore[arg-type]
    back = transform.apply(Mi, transform.apply(M, p, vectors=vectors), vectors=vectors)  # type: ignore[arg-type]
    np.testing.assert_allclose(back, p, atol=1e-9 * max(1.0, np.abs(p).max(), np.abs(t).max()))


def test_inverse_of_a_general_affine_and_a_singular_one() -> None:
    M = np.array([[2, 1, 0, 0], [0, 1, 0.5, 0], [0, 0, 3, 0], [1, 2, 3, 1.0]])
    np.testing.assert_allclose(transform.inverse(M, vectors="row") @ M, np.eye(4), atol=1e-15)
    with pytest.raises(SingularMatrixError):
        transform.inverse(transform.from_parts([1, 0, 1], quaternion.identity(), [0, 0, 0],
                                               vectors="row"), vectors="row")  # fmt: skip


@pytest.mark.parametrize("vectors", ["row", "column"])
def test_chain_applies_in_order(vectors: str) -> None:
    rng = np.random.default_rng(3)
    n = 9
    Ms = transform.from_parts(rng.uniform(0.5, 2, (n, 3)), random_quaternions(n, 4),
                              rng.normal(size=(n, 3)), vectors=vectors)  # type: ignore[arg-type]  # fmt: skip
    p = rng.normal(size=(20, 3))
    expected = p
    for M in Ms:
        expected = transform.apply(M, expected, vectors=vectors)  # type: ignore[arg-type]
    chained = transform.chain(Ms, vectors=vectors)  # type: ignore[arg-type]
    np.testing.assert_allclose(transform.apply(chained, p, vectors=vectors), expected, atol=1e-12)  # type: ignore[arg-type]
    product = Ms[0]
    for M in Ms[1:]:
        product = product @ M if vectors == "row" else M @ product
    np.testing.assert_allclose(chained, product, atol=1e-12)


def test_mirroring_a_transform_mirrors_its_parts() -> None:
    mirror = axes.ChangeOfBasis.between("RUF", "RUB")
    q = axis_angle.to_quaternion([1, 2, 3], 0.7)
    s, t = np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, 6.0])
    for vectors in ("row", "column"):
        M = transform.from_parts(s, q, t, vectors=vectors)
        mirrored = transform.from_parts(s, mirror_quaternion(q), mirror_points(t), vectors=vectors)
        np.testing.assert_allclose(mirror.transform(M), mirrored, atol=1e-15)


@pytest.mark.parametrize("size", [1e-300, 1e-150, 1e150, 1e300])
def test_huge_and_tiny_scales(size: float) -> None:
    q = axis_angle.to_quaternion([1, 2, 3], 0.4)
    s = np.array([1.0, 2.0, 3.0]) * size
    M = transform.from_parts(s, q, [1, 2, 3], vectors="row")
    s2, q2, _ = transform.to_parts(M, vectors="row")
    np.testing.assert_allclose(s2, s, rtol=1e-14)
    assert rotation_distance(q2, q) < 1e-14
    Mi = transform.inverse(M, vectors="row")
    np.testing.assert_allclose(Mi[:3, :3] @ M[:3, :3], np.eye(3), atol=1e-14)
