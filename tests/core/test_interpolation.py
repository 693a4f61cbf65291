"""Slerp, nlerp, the C2 spline and Cardan lerp: scipy as oracle, constant rate, shortest arc,
degenerate keys, angular velocity, extrapolation and the errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, RotationSpline, Slerp

from service.core import axis_angle, euler, interpolation, quaternion
from service.core.errors import KeyTimesError, OutOfRangeError, SplineDivergenceError, ZeroNormError

from ..helpers import SettledSpline, from_scipy, random_quaternions, rotation_distance
from ..strategies import quaternions

METHODS = ["slerp", "nlerp", "spline", "cardan_lerp"]
# The spline matches scipy's RotationSpline to rounding (same algorithm, measured 1e-14 rad); the
# documented tolerance leaves room for a different BLAS or the last of the 1e-9 iterations.
SPLINE_TOLERANCE = 1e-10


def timeline(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """n random keys at random increasing times, and sample times spanning them (keys included)."""
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.05, 2.0, size=n)) - 1.0
    keys = random_quaternions(n, seed)
    samples = np.concatenate([times, rng.uniform(times[0], times[-1], size=500)])
    return keys, times, samples


def to_rot(q: np.ndarray) -> Rotation:
    return Rotation.from_quat(q[..., [1, 2, 3, 0]])


@pytest.mark.parametrize(("n", "seed"), [(2, 1), (3, 2), (5, 3), (40, 4)])
def test_slerp_matches_scipy_slerp(n: int, seed: int) -> None:
    keys, times, samples = timeline(n, seed)
    q, _ = interpolation.sample(keys, times, samples, method="slerp")
    expected = Slerp(times, to_rot(keys))(samples)
    assert rotation_distance(q, from_scipy(expected)).max() <= 1e-12


@pytest.mark.parametrize(("n", "seed"), [(2, 5), (3, 6), (4, 7), (9, 8), (20, 1), (200, 5)])
def test_spline_matches_scipy_rotation_spline(n: int, seed: int) -> None:
    keys, times, samples = timeline(n, seed)
    q, omega = interpolation.sample(keys, times, samples, method="spline")
    spline = SettledSpline(times, to_rot(keys))
    assert rotation_distance(q, from_scipy(spline(samples))).max() <= SPLINE_TOLERANCE
    rates = spline(samples, 1)  # scipy's angular rate is the body-frame one
    assert np.abs(omega - rates).max() <= SPLINE_TOLERANCE * max(1.0, np.abs(rates).max())


def test_where_scipy_stops_unsettled_the_spline_goes_on() -> None:
    """scipy's default RotationSpline stops after 10 solves: on these 20 random keys its answer
    is 0.36 rad from the spline it defines (the rate iteration had not settled) and its angular
    acceleration jumps at the keys; the service's is that spline, C2 at every key."""
    keys, times, samples = timeline(20, 2)
    q, _ = interpolation.sample(keys, times, samples, method="spline")
    unsettled = RotationSpline(times, to_rot(keys))
    assert rotation_distance(q, from_scipy(unsettled(samples))).max() > 0.1
    settled = SettledSpline(times, to_rot(keys))
    assert rotation_distance(q, from_scipy(settled(samples))).max() <= SPLINE_TOLERANCE
    eps = 1e-9
    for spline, worst in ((unsettled, 0.05), (settled, 1e-5)):
        jumps = spline(times[1:-1] + eps, 2) - spline(times[1:-1] - eps, 2)
        size = np.linalg.norm(spline(times[1:-1] + eps, 2), axis=1)
        ratio = np.linalg.norm(jumps, axis=1) / size
        assert (ratio.max() > worst) if spline is unsettled else (ratio.max() < worst)


def test_spline_is_c2_at_interior_keys() -> None:
    keys, times, _ = timeline(6, 10)
    h = 1e-4
    offsets = np.array([-2 * h, -h, -1e-9, 1e-9, h, 2 * h])
    for t in times[1:-1]:
        _, w = interpolation.sample(keys, times, t + offsets, method="spline")
        np.testing.assert_allclose(w[2], w[3], atol=1e-6)  # angular velocity continuous
        before, after = (w[1] - w[0]) / h, (w[5] - w[4]) / h
        np.testing.assert_allclose(before, after, atol=1e-2 * np.abs(before).max())  # accel.
    # piecewise slerp, by contrast, jumps
    _, (before, after) = interpolation.sample(keys, times, times[2] + offsets[2:4])
    assert np.abs(before - after).max() > 1e-2


@pytest.mark.parametrize("method", METHODS)
def test_angular_velocity_is_the_derivative(method: str) -> None:
    keys, times, _ = timeline(5, 11)
    rng = np.random.default_rng(12)
    t = rng.uniform(times[0] + 1e-3, times[-1] - 1e-3, size=200)
    t = t[np.min(np.abs(t[:, None] - times[None]), axis=1) > 1e-4]  # not across a key
    h = 1e-6
    _, omega = interpolation.sample(keys, times, t, method=method)  # type: ignore[arg-type]
    before, _ = interpolation.sample(keys, times, t - h, method=method)  # type: ignore[arg-type]
    after, _ = interpolation.sample(keys, times, t + h, method=method)  # type: ignore[arg-type]
    numeric = interpolation.relative_rotvec(before, after) / (2 * h)  # body frame
    np.testing.assert_allclose(omega, numeric, atol=1e-7 * max(1.0, np.abs(omega).max()))


@pytest.mark.parametrize("method", METHODS)
def test_every_method_is_exact_at_the_keys(method: str) -> None:
    keys, times, _ = timeline(7, 13)
    q, _ = interpolation.sample(keys, times, times, method=method)  # type: ignore[arg-type]
    np.testing.assert_array_equal(q, keys)


@given(quaternions(), quaternions(), st.integers(min_value=2, max_value=40))
def test_slerp_takes_equal_angular_steps(p: np.ndarray, q: np.ndarray, n: int) -> None:
    frames, _ = interpolation.sample(np.stack([p, q]), [0, 1], np.linspace(0, 1, n))
    steps = quaternion.angle_between(frames[:-1], frames[1:])
    total = quaternion.angle_between(p, q)
    assert total <= np.pi + 1e-12  # the shorter arc
    np.testing.assert_allclose(steps, total / (n - 1), atol=1e-12)
    np.testing.assert_allclose(quaternion.angle_between(p, frames), np.linspace(0, total, n),
                               atol=1e-12)  # fmt: skip


def test_nlerp_and_cardan_lerp_do_not_take_equal_steps() -> None:
    p = quaternion.identity()
    q = axis_angle.to_quaternion([1, 1, 0], 2.5)
    for method in ("nlerp", "cardan_lerp"):
        frames, _ = interpolation.sample(np.stack([p, q]), [0, 1], np.linspace(0, 1, 11),
                                         method=method)  # fmt: skip
        steps = quaternion.angle_between(frames[:-1], frames[1:])
        assert steps.max() / steps.min() > 1.1, method
        assert rotation_distance(frames[-1], q) < 1e-15  # still exact at the ends


@given(quaternions())
def test_a_key_and_its_negative_stay_put(q: np.ndarray) -> None:
    keys = np.stack([q, -q])
    for method in ("slerp", "nlerp", "spline"):
        frames, omega = interpolation.sample(keys, [0, 1], np.linspace(0, 1, 5),
                                             method=method)  # fmt: skip
        assert rotation_distance(frames, np.broadcast_to(q, frames.shape)).max() < 1e-15
        assert np.abs(omega).max() == 0
    # the direct path has no axis for the full turn from q to -q: it stays put too
    frames, _ = interpolation.sample(keys, [0, 1], np.linspace(0, 1, 5), shortest=False)
    assert rotation_distance(frames, np.broadcast_to(q, frames.shape)).max() < 1e-15


def test_direct_path_goes_the_long_way() -> None:
    p = quaternion.identity()
    q = -axis_angle.to_quaternion([0, 0, 1], 0.5)  # the same rotation as +0.5 about z
    u = np.linspace(0, 1, 9)
    short, _ = interpolation.sample(np.stack([p, q]), [0, 1], u)
    long, omega = interpolation.sample(np.stack([p, q]), [0, 1], u, shortest=False)
    np.testing.assert_allclose(quaternion.angle_between(p, short), 0.5 * u, atol=1e-15)
    # the long way: -(2π - 0.5) about z
    np.testing.assert_allclose(omega, [[0, 0, -(2 * np.pi - 0.5)]] * 9, atol=1e-14)
    assert rotation_distance(long[4], axis_angle.to_quaternion([0, 0, 1], 0.25 - np.pi)) < 1e-14
    nl, _ = interpolation.sample(np.stack([p, q]), [0, 1], u, method="nlerp", shortest=False)
    assert rotation_distance(nl[4], long[4]) < 1e-15  # the same great circle, met half way


def test_nlerp_direct_through_zero_is_an_error() -> None:
    q = axis_angle.to_quaternion([0, 1, 0], 1.0)
    with pytest.raises(ZeroNormError) as info:
        interpolation.sample(np.stack([q, -q]), [0, 1], [0.25, 0.5], method="nlerp",
                             shortest=False)  # fmt: skip
    assert info.value.field == "path"


@pytest.mark.parametrize("angle", [0.0, 1e-300, 1e-15, 1e-9, 1e-5, 1e-3])
@pytest.mark.parametrize("method", METHODS)
def test_nearly_identical_keys(angle: float, method: str) -> None:
    u = np.linspace(0, 2, 21)
    p = axis_angle.to_quaternion([0.3, -0.2, 0.9], 1.1)
    q = quaternion.multiply(p, axis_angle.to_quaternion([1, 2, 3], angle))
    frames, omega = interpolation.sample(np.stack([p, q, p]), [0, 1, 2], u,
                                         method=method)  # type: ignore[arg-type]  # fmt: skip
    assert np.all(np.isfinite(frames)) and np.all(np.isfinite(omega))
    np.testing.assert_allclose(np.linalg.norm(frames, axis=1), 1, atol=1e-15)
    assert quaternion.angle_between(p, frames).max() <= 1.5 * angle + 1e-15
    # from the identity the tiny angles are exact, so relative precision can be checked
    one = quaternion.identity()
    q = axis_angle.to_quaternion([1, 2, 3], angle)
    frames, omega = interpolation.sample(np.stack([one, q]), [0, 1], u[:11],
                                         method=method)  # type: ignore[arg-type]  # fmt: skip
    if method in ("slerp", "spline"):  # constant rate (with two keys the spline is slerp)
        np.testing.assert_allclose(quaternion.angle_between(one, frames), angle * u[:11],
                                   rtol=1e-14, atol=0)  # fmt: skip
        expected = np.broadcast_to(axis_angle.quaternion_to_rotvec(q), omega.shape)
        np.testing.assert_allclose(omega, expected, rtol=1e-14, atol=0)


def test_extrapolation_policies() -> None:
    keys, times, _ = timeline(4, 14)
    outside = [times[0] - 0.01, times[-1] + 0.02]
    with pytest.raises(OutOfRangeError) as info:
        interpolation.sample(keys, times, [times[0], *outside])
    assert (info.value.field, info.value.index) == ("times", (1,))
    for method in METHODS:
        q, omega = interpolation.sample(keys, times, outside, method=method,  # type: ignore[arg-type]
                                        extrapolation="clamp")  # fmt: skip
        np.testing.assert_array_equal(q, keys[[0, -1]])
        assert np.all(omega == 0)
        ends, end_omega = interpolation.sample(keys, times, times[[0, -1]], method=method)  # type: ignore[arg-type]
        q, omega = interpolation.sample(keys, times, outside, method=method,  # type: ignore[arg-type]
                                        extrapolation="extrapolate")  # fmt: skip
        # the motion continues at each end key's angular velocity
        np.testing.assert_array_equal(omega, end_omega)
        turned = interpolation.relative_rotvec(ends, q)
        np.testing.assert_allclose(turned, [-0.01 * end_omega[0], 0.02 * end_omega[1]], atol=1e-13)
    # for slerp that is the segment's own formula continued: q0 (q0⁻¹ q1)ᵘ with u < 0
    q, _ = interpolation.sample(keys, times, [times[0] - 0.5], extrapolation="extrapolate")
    u = -0.5 / (times[1] - times[0])
    assert rotation_distance(q[0], interpolation.slerp(keys[0], keys[1], u)) < 1e-14


@pytest.mark.parametrize(
    ("times", "index"),
    [([0.0], ()), ([0.0, 0.0], (1,)), ([0.0, 1.0, 0.5], (2,)), ([0.0, 1.0, 1.0, 2.0], (2,))],
)
def test_key_times_must_increase(times: list[float], index: tuple[int, ...]) -> None:
    with pytest.raises(KeyTimesError) as info:
        interpolation.check_times(times)
    assert (info.value.field, info.value.index) == ("time", index)


def test_frame_times() -> None:
    np.testing.assert_array_equal(interpolation.frame_times(0.0, 1.0, 4.0), [0, 0.25, 0.5, 0.75, 1])
    assert interpolation.frame_times(0.0, 1.0, 30.0)[-1] == 1.0  # 30 · (1/30) rounds, still ends
    np.testing.assert_allclose(interpolation.frame_times(1.0, 2.0, 2.5), [1.0, 1.4, 1.8])
    assert interpolation.frame_count(1e308, 1e308) == 2**62 + 1


@pytest.mark.parametrize("m", [1, 2, 3, 4, 7, 8, 33])
def test_block_tridiagonal_solver(m: int) -> None:
    rng = np.random.default_rng(m)
    L, U = rng.normal(size=(2, m, 3, 3))
    D = rng.normal(size=(m, 3, 3)) + 8 * np.eye(3)
    b = rng.normal(size=(m, 3))
    dense = np.zeros((3 * m, 3 * m))
    for k in range(m):
        dense[3 * k : 3 * k + 3, 3 * k : 3 * k + 3] = D[k]
        if k:
            dense[3 * k : 3 * k + 3, 3 * k - 3 : 3 * k] = L[k]
        if k < m - 1:
            dense[3 * k : 3 * k + 3, 3 * k + 3 : 3 * k + 6] = U[k]
    x = interpolation._solve_factored(interpolation._factor_block_tridiagonal(L, D, U), b)
    np.testing.assert_allclose(x, np.linalg.solve(dense, b.ravel()).reshape(m, 3), atol=1e-14)


def test_large_spline_is_finite_and_exact_at_keys() -> None:
    # 2000 keys of a smooth motion (a slowly varying rotation vector), unevenly spaced
    rng = np.random.default_rng(15)
    times = np.cumsum(rng.uniform(0.05, 2.0, size=2000))
    keys = axis_angle.rotvec_to_quaternion(
        np.stack([np.sin(0.01 * times), np.cos(0.013 * times), 0.3 * np.sin(0.007 * times)], axis=1)
    )
    samples = np.concatenate([times, rng.uniform(times[0], times[-1], size=500)])
    q, omega = interpolation.sample(keys, times, samples, method="spline")
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(omega))
    assert rotation_distance(q[:2000], keys).max() == 0
    spline = RotationSpline(times, to_rot(keys))
    assert rotation_distance(q, from_scipy(spline(samples))).max() <= SPLINE_TOLERANCE


def test_diverging_spline_is_an_error_not_an_answer() -> None:
    """Random keys (turns up to π between keys 0.05-2 apart) where the rate iteration never
    settles: scipy's RotationSpline, even allowed the same iterations, answers a spline whose
    angular acceleration jumps at a key; the service refuses, naming that key."""
    for n, seed in ((200, 9), (50, 3), (2000, 15)):
        keys, times, samples = timeline(n, seed)
        with pytest.raises(SplineDivergenceError) as info:
            interpolation.sample(keys, times, samples, method="spline")
        (key,) = info.value.index
        assert info.value.field == "keys" and 0 < key < n - 1
        if n <= 200:
            spline = SettledSpline(times, to_rot(keys))
            t = times[key]
            before, after = spline([t - 1e-9, t + 1e-9], 2)
            assert np.linalg.norm(after - before) > 1e-3 * np.linalg.norm(after)


# The example: the rate iteration oscillates (a limit cycle, not a slow convergence):
# the angular acceleration jumps by ~107 % at t = 0.52 whatever the number of iterations.
OSCILLATING_TIMES = [0.0, 0.02, 0.52, 1.02]
OSCILLATING_CARDAN_DEG = [(0, 0, 0), (-150, 160, -10), (70, 160, 130), (-160, 0, -170)]


def test_an_oscillating_rate_iteration_is_refused() -> None:
    keys = euler.cardan_to_quaternion(np.deg2rad(OSCILLATING_CARDAN_DEG))
    with pytest.raises(SplineDivergenceError):
        interpolation.sample(keys, OSCILLATING_TIMES, [0.5], method="spline")


def test_identical_keys_at_vanishing_spacing_are_identity_frames() -> None:
    """h² = 1e-400 underflowed to 0 and made the rates 0/0 (spline-diverged): the spline of
    three identical keys is the identity, as slerp's is."""
    keys = np.broadcast_to(quaternion.identity(), (3, 4))
    times = [0.0, 1e-200, 1.0]
    samples = [0.0, 1e-200, 0.25, 1.0]
    for method in METHODS:
        q, omega = interpolation.sample(keys, times, samples, method=method)  # type: ignore[arg-type]
        np.testing.assert_array_equal(q, np.broadcast_to(quaternion.identity(), (4, 4)))
        np.testing.assert_array_equal(omega, 0)


def random_walk(n: int, rng: np.random.Generator, turn: float) -> np.ndarray:
    """n keys, each turned from the one before by up to ``turn`` about a random axis."""
    steps = axis_angle.to_quaternion(rng.normal(size=(n - 1, 3)), rng.uniform(0, turn, n - 1))
    q = [quaternion.identity()]
    for step in steps:
        q.append(quaternion.multiply(q[-1], step))
    return np.array(q)


@pytest.mark.parametrize("kind", ["even random keys", "even turns to π", "animation"])
def test_even_and_animation_timelines_are_accepted_and_c2(kind: str) -> None:
    """Evenly spaced keys (even entirely random ones) and animation-like timelines (turns up to
    60° at 30, 24 or fewer frames per second) are accepted, and their angular acceleration is
    continuous at every key to 1e-6 of its size."""
    rng = np.random.default_rng(16)
    worst = 0.0
    for _ in range(40):
        n = int(rng.integers(3, 30))
        if kind == "even random keys":
            keys, times = random_quaternions(n, int(rng.integers(1 << 30))), np.arange(n) * 0.5
        elif kind == "even turns to π":
            keys, times = random_walk(n, rng, np.pi), np.arange(n, dtype=float)
        else:
            gaps = rng.choice([1 / 30, 1 / 24, 5 / 30, 0.5, 1.0], size=n - 1)
            times = np.concatenate([[0], np.cumsum(gaps * rng.uniform(0.8, 1.25, n - 1))])
            keys = random_walk(n, rng, np.deg2rad(60))
        eps = 1e-9 * np.diff(times).min()
        inner = times[1:-1]
        _, _, before = interpolation.evaluate(keys, times, inner - eps, method="spline")
        _, _, after = interpolation.evaluate(keys, times, inner, method="spline")
        assert before is not None and after is not None
        size = np.maximum(np.linalg.norm(after, axis=1), 1e-3)
        worst = max(worst, float((np.linalg.norm(after - before, axis=1) / size).max()))
    assert worst < 1e-6, worst
