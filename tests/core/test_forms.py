"""Modified Rodrigues parameters and Davenport angles against scipy, with their special cases and
the conditions on Davenport axes."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from service.core import davenport, mrp
from service.core.errors import DavenportAxesError, RotationError, ZeroNormError

from ..helpers import angle_difference, from_scipy, random_quaternions, rotation_distance, to_scipy

Q = np.concatenate(
    [
        random_quaternions(1000, 41),
        np.eye(4),
        -np.eye(4),
        [[np.cos(1e-9), np.sin(1e-9), 0, 0], [1e-9, 0, 1, 0]],
    ]
)
Q = Q / np.linalg.norm(Q, axis=1, keepdims=True)
E = np.eye(3)


def test_mrp_round_trip_and_scipy() -> None:
    p = mrp.from_quaternion(Q)
    assert np.linalg.norm(p, axis=1).max() <= 1 + 1e-15  # the angle in [0, π]
    # A half turn has two MRP of length 1, p and −p: the one of the canonical quaternion is
    # given (first non-zero component positive); scipy's follows the sign of a zero w.
    half = np.abs(Q[:, 0]) == 0
    np.testing.assert_allclose(p[~half], to_scipy(Q[~half]).as_mrp(), rtol=0, atol=1e-15)
    np.testing.assert_allclose(p[half], Q[half, 1:] * np.sign(Q[half, 1:].sum(axis=1))[:, None])
    assert rotation_distance(mrp.to_quaternion(p), Q).max() < 1e-15


@pytest.mark.parametrize("scale", [1e-300, 1e-8, 0.5, 1.0, 2.0, 1e8, 1e150, 1e300])
def test_any_finite_mrp_is_a_rotation(scale: float) -> None:
    """p and its shadow −p/|p|² are one rotation; lengths near 1e308 neither overflow nor lose
    the direction, lengths near 1e-300 keep full relative precision."""
    p = np.random.default_rng(42).normal(size=(50, 3)) * scale
    q = mrp.to_quaternion(p)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1, atol=1e-15)
    if 1e-150 < scale < 1e150:  # where scipy's |p|² itself neither overflows nor underflows
        assert rotation_distance(q, from_scipy(Rotation.from_mrp(p))).max() < 1e-14
    shadow = -p / np.sum(p * p, axis=1, keepdims=True) if 1e-150 < scale < 1e150 else None
    if shadow is not None:
        assert rotation_distance(mrp.to_quaternion(shadow), q).max() < 1e-14
    if scale == 1e-300:
        np.testing.assert_allclose(q[:, 1:], 2 * p, rtol=1e-15)
    big = mrp.to_quaternion([[1.7e308, 1.7e308, 0.0]])  # a near-full turn about (1, 1, 0)
    assert rotation_distance(big, np.array([[1.0, 0, 0, 0]])) < 1e-15


def _axes(rng: np.random.Generator, lam: float | None = None) -> np.ndarray:
    n1 = rng.normal(size=3)
    n1 /= np.linalg.norm(n1)
    n2 = np.cross(n1, rng.normal(size=3))
    n2 /= np.linalg.norm(n2)
    if lam is None:
        n3 = np.cross(n2, rng.normal(size=3))
    else:  # at angle lam from n1, in the plane perpendicular to n2
        n3 = np.cos(lam) * n1 + np.sin(lam) * np.cross(n1, n2)
    n3 /= np.linalg.norm(n3)
    return np.array([n1, n2, n3]) * rng.uniform(0.5, 3.0, size=(3, 1))  # any lengths


EXACT_AXES = [
    [[0, 0, 1], [1, 0, 0], [0, 0, 1]],  # z-x-z: λ = 0
    [[0, 0, 1], [1, 0, 0], [0, 0, -1]],  # λ = π
    [[1, 0, 0], [0, 1, 0], [0, 0, 1]],  # the Tait–Bryan x-y-z
    [[1, 0, 0], [0, 0, 1], [0, 1, 0]],
    [[0, 2, 0], [3, 0, 0], [0, 0, -1]],
]


@pytest.mark.parametrize("frame", ["extrinsic", "intrinsic"])
def test_davenport_matches_scipy(frame: str) -> None:
    rng = np.random.default_rng(43)
    cases = [np.array(a, dtype=float) for a in EXACT_AXES]
    cases += [_axes(rng) for _ in range(20)] + [_axes(rng, lam) for lam in (0.3, 2.0, -1.0)]
    for axes in cases:
        angles, lock = davenport.from_quaternion(Q, axes, frame)  # type: ignore[arg-type]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # scipy's gimbal-lock warning
            expected = to_scipy(Q).as_davenport(axes, frame)
        assert angle_difference(angles, expected).max() < 1e-12  # π and −π are one angle
        assert np.all((-np.pi <= angles) & (angles < np.pi))
        back = davenport.to_quaternion(axes, angles, frame)  # type: ignore[arg-type]
        # the angles reproduce the rotation (at gimbal lock to within the 1e-7 lock band)
        error = rotation_distance(back, Q)
        assert error[~lock].max() < 1e-14 and error.max() < 2e-7
        theirs = from_scipy(Rotation.from_davenport(axes, frame, angles))
        assert rotation_distance(back, theirs).max() < 1e-14


@pytest.mark.parametrize("frame", ["extrinsic", "intrinsic"])
def test_davenport_with_the_first_axis_repeated_is_rounding_proof(frame: str) -> None:
    """n₃ = ±n₁ to rounding (λ = 0 or π): the angle set does not flip with the sign of a 1e-17
    residue (scipy's does); the angles are still the same rotation as scipy's."""
    rng = np.random.default_rng(44)
    for lam in (0.0, np.pi):
        axes = _axes(rng, lam)
        angles, _ = davenport.from_quaternion(Q, axes, frame)  # type: ignore[arg-type]
        middle = angles[:, 1]
        assert np.all(middle >= -1e-15) if lam == 0 else np.all(middle <= 1e-15)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            theirs = to_scipy(Q).as_davenport(axes, frame)
        same = from_scipy(Rotation.from_davenport(axes, frame, theirs))
        ours = davenport.to_quaternion(axes, angles, frame)  # type: ignore[arg-type]
        assert rotation_distance(ours, same).max() < 2e-7  # both within the lock band


def test_davenport_gimbal_lock_is_flagged() -> None:
    axes = np.array(EXACT_AXES[2], dtype=float)
    q = davenport.to_quaternion(axes, [[0.3, np.pi / 2, 0.2], [0.3, 0.5, 0.2]], "extrinsic")
    angles, lock = davenport.from_quaternion(q, axes, "extrinsic")
    assert lock.tolist() == [True, False]
    assert angles[0, 2] == 0
    assert rotation_distance(davenport.to_quaternion(axes, angles, "extrinsic"), q).max() < 1e-7


@pytest.mark.parametrize(
    ("axes", "error", "index"),
    [
        ([[1, 0, 0], [1, 1e-6, 0], [0, 0, 1]], DavenportAxesError, ()),
        ([[1, 0, 0], [0, 1, 0], [0, 1, 1e-3]], DavenportAxesError, ()),
        ([[1, 0, 0], [-1, 1e-9, 0], [0, 0, 1]], DavenportAxesError, ()),  # scipy's as_ misses it
        ([[0, 0, 0], [0, 1, 0], [1, 0, 0]], ZeroNormError, (0,)),
        ([[1, 0, 0], [0, 1e-320, 0], [1, 0, 0]], ZeroNormError, (1,)),
    ],
)
def test_davenport_axis_conditions(
    axes: list[list[float]], error: type[RotationError], index: tuple[int]
) -> None:
    with pytest.raises(error) as info:
        davenport.check_axes(axes)
    assert info.value.field == "axes"
    assert info.value.index == index


def test_davenport_tolerance_is_scipys() -> None:
    """Within 1e-7 of perpendicular is accepted, as by scipy's from_davenport."""
    axes = [[1, 0.9e-7, 0], [0, 1, 0], [0, 0, 1]]
    davenport.check_axes(axes)
    Rotation.from_davenport(np.array(axes), "extrinsic", [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="orthogonal"):
        Rotation.from_davenport(np.array([[1, 1.1e-7, 0], [0, 1, 0], [0, 0, 1]]), "e", [0, 0, 0])
    with pytest.raises(DavenportAxesError):
        davenport.check_axes([[1, 1.1e-7, 0], [0, 1, 0], [0, 0, 1]])
