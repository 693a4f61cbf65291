"""Every conversion path of the core against scipy.spatial.transform (the independent oracle).

``measure()`` returns the worst error of each path over >= 1000 uniform random rotations plus
hard cases (gimbal lock and its neighbourhood, angles near π, tiny angles). It is used by
tests/core/test_oracle.py (which asserts each error <= 1e-12) and by bench/accuracy.py (which
prints the table). Errors: rotations by geodesic angle (rad), matrices and points by max abs
difference, angles by wrapped abs difference (rad).
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial.transform import RigidTransform, Rotation, Slerp

from service.core import (
    axis_angle,
    davenport,
    euler,
    geometry,
    interpolation,
    matrix,
    mrp,
    quaternion,
    transform,
)
from service.core.euler import SEQUENCES

from .helpers import (
    Array,
    SettledSpline,
    angle_difference,
    from_scipy,
    random_quaternions,
    rotation_distance,
)

N = 1000
FRAMES: tuple[euler.Frame, ...] = ("extrinsic", "intrinsic")


def scipy_seq(sequence: str, frame: str) -> str:
    return sequence if frame == "extrinsic" else sequence.upper()


def hard_quaternions() -> Array:
    """Identity, half turns about each axis and diagonals, angles near π and tiny angles."""
    rng = np.random.default_rng(11)
    axes = np.concatenate([np.eye(3), -np.eye(3), rng.normal(size=(40, 3))])
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = [0.0, 1e-300, 1e-12, 1e-8, 1e-4, np.pi - 1e-12, np.pi - 1e-8, np.pi - 1e-4, np.pi]
    aa = np.array([(*a, t) for a in axes for t in angles])
    return axis_angle.to_quaternion(aa[:, :3], aa[:, 3])


def gimbal_angles(sequence: str) -> Array:
    """Euler angles whose middle angle is at, or within 1e-4 of, its singular value."""
    rng = np.random.default_rng(12)
    singular = [np.pi / 2, -np.pi / 2] if sequence[0] != sequence[2] else [0.0, np.pi]
    offsets = [0.0, 1e-12, -1e-12, 5e-8, -5e-8, 2e-7, -2e-7, 1e-6, -1e-6, 1e-4, -1e-4]
    a = rng.uniform(-np.pi, np.pi, size=(len(singular) * len(offsets) * 10, 3))
    a[:, 1] = np.repeat([s + o for s in singular for o in offsets], 10)
    if sequence[0] == sequence[2]:  # proper Euler: the middle angle lives in [0, π]
        a[:, 1] = np.abs(a[:, 1])
    return a


def samples() -> Array:
    return np.concatenate([random_quaternions(N, seed=10), hard_quaternions()])


def measure() -> dict[str, float]:
    q = samples()
    R = Rotation.from_quat(q[:, [1, 2, 3, 0]])
    err: dict[str, float] = {}

    def record(path: str, values: Array) -> None:
        err[path] = max(err.get(path, 0.0), float(np.max(values)))

    # matrices
    record(
        "quaternion->matrix (column)",
        np.abs(matrix.from_quaternion(q, vectors="column") - R.as_matrix()).max(axis=(1, 2)),
    )
    record(
        "quaternion->matrix (row)",
        np.abs(matrix.from_quaternion(q, vectors="row") - np.swapaxes(R.as_matrix(), 1, 2)).max(
            axis=(1, 2)
        ),
    )
    record(
        "matrix->quaternion",
        rotation_distance(matrix.to_quaternion(R.as_matrix(), vectors="column"), q),
    )
    record(
        "matrix (row)->quaternion",
        rotation_distance(matrix.to_quaternion(np.swapaxes(R.as_matrix(), 1, 2), vectors="row"), q),
    )
    off = R.as_matrix() + 1e-3 * np.random.default_rng(13).normal(size=(len(q), 3, 3))
    ours = matrix.check(off, orthonormalize=True)
    record(
        "nearest rotation (SVD)",
        np.abs(ours - Rotation.from_matrix(off).as_matrix()).max(axis=(1, 2)),
    )

    # axis-angle and rotation vectors
    rv = R.as_rotvec()
    record("quaternion->rotation_vector", np.abs(axis_angle.quaternion_to_rotvec(q) - rv).max(1))
    record("rotation_vector->quaternion", rotation_distance(axis_angle.rotvec_to_quaternion(rv), q))
    axis, angle = axis_angle.from_quaternion(q)
    record("quaternion->axis_angle", np.abs(axis * angle[:, None] - rv).max(1))
    record("axis_angle->quaternion", rotation_distance(axis_angle.to_quaternion(axis, angle), q))
    record(
        "axis_angle->matrix (radtomat)",
        np.abs(axis_angle.to_matrix(axis, angle, vectors="column") - R.as_matrix()).max((1, 2)),
    )

    # Euler angles: every sequence and frame, on the samples and around gimbal lock
    for sequence in SEQUENCES:
        for frame in FRAMES:
            s = scipy_seq(sequence, frame)
            for label, rot in (
                ("", R),
                (" near gimbal lock", Rotation.from_euler(s, gimbal_angles(sequence))),
            ):
                qq = from_scipy(rot)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", UserWarning)  # scipy's gimbal-lock warning
                    expected = rot.as_euler(s)
                got, _ = euler.from_quaternion(qq, sequence, frame)
                record(f"quaternion->euler{label}", angle_difference(got, expected).max(1))
                back = euler.to_quaternion(expected, sequence, frame)
                record(
                    f"euler->quaternion{label}",
                    rotation_distance(back, from_scipy(Rotation.from_euler(s, expected))),
                )

    # operations
    rng = np.random.default_rng(14)
    points = rng.normal(size=(len(q), 3)) * 10
    record("apply (batch)", np.abs(quaternion.apply(q, points) - R.apply(points)).max(1))
    one = q[3]
    record(
        "apply (one rotation, many points)",
        np.abs(quaternion.apply(one, points) - R[3].apply(points)).max(1),
    )
    p = random_quaternions(len(q), seed=15)
    P = Rotation.from_quat(p[:, [1, 2, 3, 0]])
    record(
        "compose (p then q)",
        rotation_distance(quaternion.compose(np.stack([p, q], axis=1)), from_scipy(R * P)),
    )
    chain = np.stack([random_quaternions(7, seed=s) for s in range(50)])
    expected_chain = Rotation.identity(50)
    for k in range(7):
        expected_chain = Rotation.from_quat(chain[:, k][:, [1, 2, 3, 0]]) * expected_chain
    record(
        "compose (chains of 7)",
        rotation_distance(quaternion.compose(chain), from_scipy(expected_chain)),
    )
    record("inverse", rotation_distance(quaternion.inverse(q), from_scipy(R.inv())))
    record(
        "relative (world)", rotation_distance(quaternion.relative(p, q), from_scipy(R * P.inv()))
    )
    record(
        "relative (body)",
        rotation_distance(quaternion.relative(p, q, "body"), from_scipy(P.inv() * R)),
    )
    record("angle between", np.abs(quaternion.angle_between(p, q) - (R * P.inv()).magnitude()))

    # 4x4 transforms (scipy's RigidTransform has no scale: compare rotation + translation)
    rigid = RigidTransform.from_components(points, R).as_matrix()
    ones = np.ones_like(points)
    record(
        "4x4 from rotation and translation",
        np.abs(transform.from_parts(ones, q, points, vectors="column") - rigid).max((1, 2)),
    )
    record(
        "4x4 apply",
        np.abs(transform.apply(rigid, points[::-1], vectors="column")
               - RigidTransform.from_matrix(rigid).apply(points[::-1])).max(1),
    )  # fmt: skip

    # MRP and Davenport angles (axes 0 ⊥ 1 ⊥ 2, the first and last at an angle; z-x-z)
    half = q[:, 0] == 0  # a half turn has two MRP, ±p: ours follows the canonical sign
    record("quaternion->mrp", np.abs(mrp.from_quaternion(q[~half]) - R[~half].as_mrp()).max(1))
    p = R.as_mrp() * rng.uniform(0.1, 10, size=(len(q), 1))  # the shadow set too
    record(
        "mrp->quaternion", rotation_distance(mrp.to_quaternion(p), from_scipy(Rotation.from_mrp(p)))
    )
    for axes in (
        np.array([[1.0, 2, 0], [-2, 1, 0], [1, 2, 1.5]]),
        np.array([[0.0, 0, 1], [1, 0, 0], [0, 0, 1]]),
    ):
        for frame in FRAMES:
            ours, _ = davenport.from_quaternion(q, axes, frame)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # scipy's gimbal-lock warning
                theirs = R.as_davenport(axes, frame)
            record("quaternion->davenport", angle_difference(ours, theirs).max(1))
            back = davenport.to_quaternion(axes, theirs, frame)
            expected = from_scipy(Rotation.from_davenport(axes, frame, theirs))
            record("davenport->quaternion", rotation_distance(back, expected))

    # geometry: align (noisy weighted pairs), mean, random with a seed
    source = rng.normal(size=(100, 3)) * 3
    target = R[0].apply(source) + 0.01 * rng.normal(size=(100, 3))
    weights = rng.uniform(0.1, 2, size=100)
    aligned, rssd, sensitivity = geometry.align(source, target, weights)
    theirs_r, _, theirs_s = Rotation.align_vectors(target, source, weights, True)
    record("align: rotation", rotation_distance(aligned, from_scipy(theirs_r)))
    residual = target - theirs_r.apply(source)
    exact = np.sqrt(np.sum(weights * np.sum(residual**2, 1)))
    record("align: rssd (relative, vs the residuals)", np.array(abs(rssd / exact - 1)))
    assert sensitivity is not None
    record("align: sensitivity (relative)", np.abs(sensitivity / theirs_s - 1))
    w = rng.uniform(0, 2, size=len(q))
    record("mean (weighted)", rotation_distance(geometry.mean(q, w), from_scipy(R.mean(w))))
    record(
        "random (seeded)",
        rotation_distance(
            geometry.random(1000, 7),
            from_scipy(Rotation.random(1000, rng=np.random.default_rng(7))),
        ),
    )

    # interpolation through 50 keys at random times, sampled at 2000 times
    times = np.cumsum(rng.uniform(0.1, 2.0, size=50))
    keys = q[:50]
    at = np.concatenate([times, rng.uniform(times[0], times[-1], size=1950)])
    rotations = Rotation.from_quat(keys[:, [1, 2, 3, 0]])
    ours, _ = interpolation.sample(keys, times, at, method="slerp")
    record("slerp (keyframes)", rotation_distance(ours, from_scipy(Slerp(times, rotations)(at))))
    spline = SettledSpline(times, rotations)  # scipy's algorithm allowed our iterations
    ours, omega, alpha = interpolation.evaluate(keys, times, at, method="spline")
    record("spline (RotationSpline)", rotation_distance(ours, from_scipy(spline(at))))
    record("spline angular velocity (rad/s)", np.abs(omega - spline(at, 1)).max(1))
    assert alpha is not None
    record("spline angular acceleration (rad/s²)", np.abs(alpha - spline(at, 2)).max(1))
    return err
