"""Aligning vector pairs, the mean of rotations and random rotations, against scipy."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from service.core import geometry
from service.core.errors import (
    InvalidWeightsError,
    LengthMismatchError,
    NonFiniteError,
    NotUniqueError,
    RotationError,
    ZeroNormError,
)

from ..helpers import from_scipy, random_quaternions, rotation_distance, to_scipy


def noisy_pairs(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    source = rng.normal(size=(n, 3)) * rng.uniform(0.1, 10, size=(n, 1))
    R = Rotation.random(rng=rng)
    target = R.apply(source) + 0.05 * rng.normal(size=(n, 3))
    return source, target, rng.uniform(0.1, 3, size=n)


@pytest.mark.parametrize(("n", "seed"), [(2, 1), (3, 2), (10, 3), (1000, 4)])
@pytest.mark.parametrize("weighted", [False, True])
def test_align_matches_scipy(n: int, seed: int, weighted: bool) -> None:
    source, target, weights = noisy_pairs(n, seed)
    w = weights if weighted else None
    q, rssd, sensitivity = geometry.align(source, target, w)
    R, their_rssd, their_sensitivity = Rotation.align_vectors(
        target, source, w, return_sensitivity=True
    )
    assert rotation_distance(q, from_scipy(R)) < 1e-12
    # scipy's rssd, Σ w(|t|² + |s|²) − 2 Σ σ, cancels; ours is from the residuals
    assert rssd == pytest.approx(their_rssd, rel=1e-9)
    residual = target - R.apply(source)
    exact = np.sqrt(np.sum((weights if weighted else 1) * np.sum(residual**2, axis=1)))
    assert rssd == pytest.approx(exact, rel=1e-12)
    assert sensitivity is not None
    np.testing.assert_allclose(sensitivity, their_sensitivity, rtol=1e-10, atol=1e-14)

    # it is the minimum: any small turn away from it fits worse
    def ssd(p: np.ndarray) -> float:
        distance = np.sum((target - to_scipy(p).apply(source)) ** 2, axis=1)
        return float(np.sum((weights if weighted else 1) * distance))

    for turn in Rotation.from_rotvec(1e-4 * np.concatenate([np.eye(3), -np.eye(3)])):
        assert ssd(from_scipy(turn * to_scipy(q))) > ssd(q)  # the minimum


def test_align_is_exact_for_exact_data_and_scale_free() -> None:
    source = np.array([[1.0, 0, 0], [0, 2, 0], [0, 0, 3]])
    R = Rotation.from_rotvec([0.3, -1.2, 0.4])
    for scale in (1e-150, 1.0, 1e150):
        q, rssd, sensitivity = geometry.align(source * scale, R.apply(source) * scale)
        assert rotation_distance(q, from_scipy(R)) < 1e-15
        assert rssd <= 1e-14 * scale
        assert sensitivity is not None and np.all(np.isfinite(sensitivity))


@pytest.mark.parametrize("scale", [1e155, 1e200, 1e300])
def test_align_of_huge_vectors(scale: float) -> None:
    """The rotation and rssd of vectors near float64's top, and a sensitivity that is as small
    as it is (it scales as 1/length²: scale**2 overflowed a Python float, a 500)."""
    source = np.array([[1.0, 0, 0], [0, 2, 0], [0, 0, 3]])
    R = Rotation.from_rotvec([0.3, -1.2, 0.4])
    _, _, unit_sensitivity = geometry.align(source, R.apply(source))
    q, rssd, sensitivity = geometry.align(source * scale, R.apply(source) * scale)
    assert rotation_distance(q, from_scipy(R)) < 1e-15
    assert rssd <= 1e-14 * scale
    assert unit_sensitivity is not None and sensitivity is not None
    np.testing.assert_allclose(sensitivity, unit_sensitivity / scale / scale, rtol=1e-12,
                               atol=1e-320)  # fmt: skip


def test_align_of_vectors_too_short_for_their_sensitivity() -> None:
    """Below ~1e-154 the sensitivity (~1/length²) overflows: the error says so, and how to
    avoid it (the rotation does not depend on the vectors' scale)."""
    source = np.array([[1.0, 0, 0], [0, 2, 0]]) * 1e-160
    with pytest.raises(NonFiniteError, match="scale the vectors up") as caught:
        geometry.align(source, source[:, [1, 0, 2]])
    assert caught.value.field == "source"


@pytest.mark.parametrize(
    ("source", "target"),
    [
        ([1, 0, 0], [0, 1, 0]),
        ([2, 0, 0], [0, 1, 0]),
        ([1, 2, 3], [1, 2, 3]),
        ([1, 0, 0], [-1, 0, 0]),
        ([0.3, -0.2, 0.9], [-0.6, 0.4, -1.8]),
        ([1, 1e-9, 0], [-1, 0, 0]),
    ],
)
def test_one_pair_is_the_shortest_turn_as_in_scipy(
    source: list[float], target: list[float]
) -> None:
    q, rssd, sensitivity = geometry.align([source], [target])
    R, their_rssd = Rotation.align_vectors([target], [source])
    assert rotation_distance(q, from_scipy(R)) < 1e-12
    assert rssd == pytest.approx(their_rssd, abs=1e-12)
    assert sensitivity is None
    # it turns the direction of source onto that of target
    turned = to_scipy(q).apply(source)
    np.testing.assert_allclose(
        turned / np.linalg.norm(turned), np.array(target) / np.linalg.norm(target), atol=1e-15
    )


@pytest.mark.parametrize(
    ("source", "target", "weights"),
    [
        ([[1, 0, 0], [2, 0, 0]], [[0, 1, 0], [0, 3, 0]], None),  # parallel pairs
        ([[1, 0, 0], [-1, 0, 0]], [[0, 1, 0], [0, -1, 0]], None),  # antiparallel pairs
        ([[0.3, 0.5, 0.7], [0.6, 1.0, 1.4]], [[1, 0, 0], [2, 0, 0]], None),  # off the axes
        ([[1, 0, 0], [0, 1, 0]], [[0, 1, 0], [1, 0, 0]], [1, 0]),  # one weight left
    ],
)
def test_parallel_pairs_are_not_unique(
    source: list[list[float]], target: list[list[float]], weights: list[float] | None
) -> None:
    """scipy warns and returns one of the equally good rotations; the service says so."""
    with pytest.raises(NotUniqueError):
        geometry.align(source, target, weights)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        Rotation.align_vectors(target, source, weights)
    assert any("not uniquely" in str(w.message) for w in caught) or weights is None


@pytest.mark.parametrize(
    ("source", "target", "weights", "error", "field"),
    [
        ([[1, 0, 0], [0, 1, 0]], [[1, 0, 0]], None, LengthMismatchError, "target"),
        ([[1, 0, 0], [0, 1, 0]], [[1, 0, 0], [0, 1, 0]], [1], LengthMismatchError, "weights"),
        ([[1, 0, 0], [0, 1, 0]], [[1, 0, 0], [0, 1, 0]], [1, -1], InvalidWeightsError, "weights"),
        ([[1, 0, 0], [0, 1, 0]], [[1, 0, 0], [0, 1, 0]], [0, 0], InvalidWeightsError, "weights"),
        ([[1, 0, 0], [0, 0, 0]], [[1, 0, 0], [0, 1, 0]], None, ZeroNormError, "source"),
        ([[1, 0, 0]], [[0, 0, 0]], None, ZeroNormError, "target"),
    ],
)
def test_align_errors(
    source: list[list[float]],
    target: list[list[float]],
    weights: list[float] | None,
    error: type[RotationError],
    field: str,
) -> None:
    with pytest.raises(error) as info:
        geometry.align(source, target, weights)
    assert info.value.field == field


@pytest.mark.parametrize(("n", "seed"), [(1, 1), (2, 2), (5, 3), (1000, 4)])
def test_mean_matches_scipy(n: int, seed: int) -> None:
    q = random_quaternions(n, seed)
    q[::2] *= -1  # the sign of a quaternion does not matter
    weights = np.random.default_rng(seed).uniform(0, 2, size=n)
    for w in (None, weights):
        mean = geometry.mean(q, w)
        assert rotation_distance(mean, from_scipy(to_scipy(q).mean(w))) < 1e-12


def test_mean_of_a_cluster_is_inside_it() -> None:
    rng = np.random.default_rng(5)
    centre = Rotation.from_rotvec([0.4, 0.1, -2.0])
    spread = Rotation.from_rotvec(0.05 * rng.normal(size=(200, 3)))
    q = from_scipy(spread * centre)
    assert rotation_distance(geometry.mean(q), from_scipy(centre)) < 0.02
    # one weight on one rotation: that rotation
    w = np.zeros(200)
    w[7] = 2.5
    assert rotation_distance(geometry.mean(q, w), q[7]) < 1e-15


def test_a_balanced_mean_is_not_unique() -> None:
    identity, half = [1.0, 0, 0, 0], [0.0, 0, 0, 1]
    with pytest.raises(NotUniqueError):
        geometry.mean(np.array([identity, half]))
    geometry.mean(np.array([identity, half]), [1, 1.001])  # a tilt picks the heavier one


def test_mean_weight_errors() -> None:
    q = random_quaternions(3, 6)
    for weights, error in (
        ([1, 2], LengthMismatchError),
        ([1, -1, 1], InvalidWeightsError),
        ([0, 0, 0], InvalidWeightsError),
    ):
        with pytest.raises(error):
            geometry.mean(q, weights)


@pytest.mark.parametrize("seed", [0, 1, 12345, 2**63 - 1])
def test_random_with_a_seed_is_scipys(seed: int) -> None:
    ours = geometry.random(500, seed)
    theirs = from_scipy(Rotation.random(500, rng=np.random.default_rng(seed)))
    assert rotation_distance(ours, theirs).max() < 1e-15
    np.testing.assert_allclose(np.abs(np.sum(ours * theirs, axis=1)), 1, atol=1e-15)
    np.testing.assert_array_equal(geometry.random(500, seed), ours)  # reproducible


def test_random_without_a_seed_differs_each_time() -> None:
    a, b = geometry.random(10), geometry.random(10)
    assert rotation_distance(a, b).min() > 0
    np.testing.assert_allclose(np.linalg.norm(a, axis=1), 1, atol=1e-15)
