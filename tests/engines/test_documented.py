"""Engines that do not run here, checked against their own source code, transcribed.

Unity (Unity.Mathematics quaternion.EulerZXY), Unreal (FRotator::Quaternion() in
UnrealMath.cpp, FRotationTranslationMatrix), Godot 4 (Quaternion(const Vector3 &euler) in
quaternion.cpp and Basis::from_euler's YXZ matrix in basis.cpp), ROS tf2 (Quaternion::setRPY,
Matrix3x3::setEulerYPR, and the setEuler trap), PX4 (Quaternion(Euler), Dcm(Euler)), OpenCV
(the Rodrigues formula of cv::Rodrigues) and DirectXMath (the _XM_NO_INTRINSICS_ paths of
XMQuaternionRotationRollPitchYaw and XMMatrixRotationRollPitchYaw), each written below as the
engine writes it, on several hundred random and near-gimbal-lock triples, plus the worked
examples and shipped test vectors that docs/conventions.md §11 cites.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from numpy import cos, sin

from .common import POINTS, convert, rotate, same_sign, triples, wxyz

Array = np.ndarray
TO = ["quaternion", "matrix"]


def check(
    client: TestClient, preset: str, rotations: list[dict[str, Any]], q: Array, M: Array,
    tolerance: float = 1e-12,
) -> list[Any]:  # fmt: skip
    """The service, with ``preset``, gives quaternions ``q`` (w, x, y, z; up to sign) and
    matrices ``M`` (in the preset's vector convention)."""
    out = convert(client, {"preset": preset, "to": TO}, rotations)
    got = wxyz(out)
    assert np.abs(same_sign(q, got) - got).max() < tolerance
    assert np.abs(np.array([o["matrix"] for o in out]) - M).max() < tolerance
    return out


# --- Unity -------------------------------------------------------------------------------------


def unity_euler_zxy(x: Array, y: Array, z: Array) -> Array:
    """Unity.Mathematics quaternion.EulerZXY(float3 xyz) (radians), as (w, x, y, z)."""
    sx, sy, sz = sin(0.5 * x), sin(0.5 * y), sin(0.5 * z)
    cx, cy, cz = cos(0.5 * x), cos(0.5 * y), cos(0.5 * z)
    return np.stack([
        cx * cy * cz + sy * sz * sx,
        sx * cy * cz + sy * sz * cx,
        sy * cx * cz - sx * sz * cy,
        sz * cx * cy - sx * sy * cz,
    ], axis=-1)  # fmt: skip


def hamilton_matrix(q: Array) -> Array:
    """The column matrix of (w, x, y, z): every engine's quaternion-to-matrix formula."""
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=-2)  # fmt: skip


def test_unity_quaternion_euler(client: TestClient) -> None:
    """Quaternion.Euler(x, y, z) in degrees = EulerZXY(radians(x, y, z)); Matrix4x4 is M·v."""
    a = np.degrees(triples(seed=21, middle=0))  # x is the middle turn of z, x, y
    q = unity_euler_zxy(*np.radians(a).T)
    rotations = [{"type": "euler", "angles": {"x": x, "y": y, "z": z}} for x, y, z in a]
    check(client, "unity", rotations, q, hamilton_matrix(q))


def test_unity_shipped_and_worked_examples(client: TestClient) -> None:
    # Unity.Mathematics TestQuaternion.euler_to_quaternion: (x, y, z, w), float32 digits
    out = convert(client, {"preset": "unity", "to": ["quaternion"]},
                  [{"type": "euler", "angles": {"x": -50, "y": 28, "z": 39}},
                   {"type": "euler", "angles": {"x": 10, "y": 20, "z": 30}}])  # fmt: skip
    q = wxyz(out)
    np.testing.assert_allclose(q[0], [0.7948176, -0.3133549, 0.3435619, 0.3899215], atol=5e-8)
    np.testing.assert_allclose(q[1], [0.951549, 0.127679, 0.144878, 0.239298], atol=5e-7)


# --- Unreal ------------------------------------------------------------------------------------


def frotator_quaternion(pitch: Array, yaw: Array, roll: Array) -> Array:
    """FRotator::Quaternion() (UnrealMath.cpp), degrees, as (w, x, y, z)."""
    SP, CP = sin(np.radians(pitch) / 2), cos(np.radians(pitch) / 2)
    SY, CY = sin(np.radians(yaw) / 2), cos(np.radians(yaw) / 2)
    SR, CR = sin(np.radians(roll) / 2), cos(np.radians(roll) / 2)
    return np.stack([
        CR * CP * CY + SR * SP * SY,
        CR * SP * SY - SR * CP * CY,
        -CR * SP * CY - SR * CP * SY,
        CR * CP * SY - SR * SP * CY,
    ], axis=-1)  # fmt: skip


def frotation_matrix(pitch: Array, yaw: Array, roll: Array) -> Array:
    """FRotationTranslationMatrix's rotation rows (row vectors, v·M), degrees."""
    SP, CP = sin(np.radians(pitch)), cos(np.radians(pitch))
    SY, CY = sin(np.radians(yaw)), cos(np.radians(yaw))
    SR, CR = sin(np.radians(roll)), cos(np.radians(roll))
    return np.stack([
        np.stack([CP * CY, CP * SY, SP], -1),
        np.stack([SR * SP * CY - CR * SY, SR * SP * SY + CR * CY, -SR * CP], -1),
        np.stack([-(CR * SP * CY + SR * SY), CY * SR - CR * SP * SY, CR * CP], -1),
    ], axis=-2)  # fmt: skip


def test_unreal_frotator_is_the_ypr(client: TestClient) -> None:
    """{"type": "ypr", "yaw": Y, "pitch": P, "roll": R} = FRotator(P, Y, R)."""
    a = np.degrees(triples(seed=22, middle=1))  # (yaw, pitch, roll)
    yaw, pitch, roll = a.T
    rotations = [{"type": "ypr", "yaw": y, "pitch": p, "roll": r} for y, p, r in a]
    check(client, "unreal", rotations, frotator_quaternion(pitch, yaw, roll),
          frotation_matrix(pitch, yaw, roll))  # fmt: skip


def test_unreal_euler_angles_keep_ordinary_signs(client: TestClient) -> None:
    """Euler {x: a, y: b, z: c} (zyx intrinsic, right-hand-rule signs in FRU) =
    FRotator(Pitch = -b, Yaw = c, Roll = -a)."""
    a = np.degrees(triples(seed=23, middle=1))  # (x, y, z), y locks
    x, y, z = a.T
    rotations = [{"type": "euler", "angles": {"x": i, "y": j, "z": k}} for i, j, k in a]
    check(client, "unreal", rotations, frotator_quaternion(-y, z, -x), frotation_matrix(-y, z, -x))


def test_unreal_worked_examples(client: TestClient) -> None:
    def turned(pitch: float, yaw: float, roll: float, point: list[float]) -> Array:
        r = client.post(
            "/v1/rotate",
            json={
                "preset": "unreal",
                "points": [point],
                "rotation": {"type": "ypr", "yaw": yaw, "pitch": pitch, "roll": roll},
            },
        )
        assert r.status_code == 200, r.text
        return np.array(r.json()["points"][0])

    np.testing.assert_allclose(turned(0, 90, 0, [1, 0, 0]), [0, 1, 0], atol=1e-15)  # turn right
    np.testing.assert_allclose(turned(30, 0, 0, [1, 0, 0]), [np.sqrt(0.75), 0, 0.5], atol=1e-15)
    np.testing.assert_allclose(turned(0, 0, 90, [0, 1, 0]), [0, 0, -1], atol=1e-15)
    out = convert(client, {"preset": "unreal", "to": ["quaternion"]},
                  [{"type": "ypr", "yaw": 30, "pitch": 20, "roll": 10}])  # fmt: skip
    np.testing.assert_allclose(wxyz(out)[0], [0.951549, -0.038135, -0.189308, 0.239298],
                               atol=5e-7)  # fmt: skip


# --- Godot -------------------------------------------------------------------------------------


def godot_quaternion(x: Array, y: Array, z: Array) -> Array:
    """Quaternion(const Vector3 &p_euler) (quaternion.cpp, YXZ), as (w, x, y, z)."""
    s1, c1 = sin(0.5 * y), cos(0.5 * y)
    s2, c2 = sin(0.5 * x), cos(0.5 * x)
    s3, c3 = sin(0.5 * z), cos(0.5 * z)
    return np.stack([
        s1 * s2 * s3 + c1 * c2 * c3,
        s1 * c2 * s3 + c1 * s2 * c3,
        s1 * c2 * c3 - c1 * s2 * s3,
        -s1 * s2 * c3 + c1 * c2 * s3,
    ], axis=-1)  # fmt: skip


def godot_basis(x: Array, y: Array, z: Array) -> Array:
    """Basis::from_euler(Vector3, EULER_ORDER_YXZ), its rows (Basis * v = rows · v)."""
    sx, cx, sy, cy, sz, cz = sin(x), cos(x), sin(y), cos(y), sin(z), cos(z)
    return np.stack([
        np.stack([cy * cz + sy * sx * sz, cz * sy * sx - cy * sz, cx * sy], -1),
        np.stack([cx * sz, cx * cz, -sx], -1),
        np.stack([cy * sx * sz - cz * sy, cy * cz * sx + sy * sz, cy * cx], -1),
    ], axis=-2)  # fmt: skip


def test_godot_basis_from_euler(client: TestClient) -> None:
    a = triples(seed=24, middle=0)  # (x, y, z); x is the middle turn of Y·X·Z
    rotations = [{"type": "euler", "angles": {"x": x, "y": y, "z": z}} for x, y, z in a]
    check(client, "godot", rotations, godot_quaternion(*a.T), godot_basis(*a.T))


# --- ROS tf2 and PX4 ---------------------------------------------------------------------------


def tf2_set_rpy(roll: Array, pitch: Array, yaw: Array) -> Array:
    """tf2::Quaternion::setRPY (fixed axes x, y, z), as (w, x, y, z)."""
    sr, cr = sin(0.5 * roll), cos(0.5 * roll)
    sp, cp = sin(0.5 * pitch), cos(0.5 * pitch)
    sy, cy = sin(0.5 * yaw), cos(0.5 * yaw)
    return np.stack([
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ], axis=-1)  # fmt: skip


def tf2_set_euler_ypr(yaw: Array, pitch: Array, roll: Array) -> Array:
    """tf2::Matrix3x3::setEulerYPR (what setRPY calls), rows of the column matrix."""
    ci, cj, ch = cos(roll), cos(pitch), cos(yaw)
    si, sj, sh = sin(roll), sin(pitch), sin(yaw)
    cc, cs, sc, ss = ci * ch, ci * sh, si * ch, si * sh
    return np.stack([
        np.stack([cj * ch, sj * sc - cs, sj * cc + ss], -1),
        np.stack([cj * sh, sj * ss + cc, sj * cs - sc], -1),
        np.stack([-sj, cj * si, cj * ci], -1),
    ], axis=-2)  # fmt: skip


def tf2_set_euler(yaw: Array, pitch: Array, roll: Array) -> Array:
    """tf2::Quaternion::setEuler(yaw, pitch, roll): "yaw about Y, pitch about X, roll about Z"."""
    sy, cy = sin(0.5 * yaw), cos(0.5 * yaw)
    sp, cp = sin(0.5 * pitch), cos(0.5 * pitch)
    sr, cr = sin(0.5 * roll), cos(0.5 * roll)
    return np.stack([
        cr * cp * cy + sr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        sr * cp * cy - cr * sp * sy,
    ], axis=-1)  # fmt: skip


def test_ros_set_rpy(client: TestClient) -> None:
    a = triples(seed=25, middle=1)  # (roll, pitch, yaw)
    roll, pitch, yaw = a.T
    q, M = tf2_set_rpy(roll, pitch, yaw), tf2_set_euler_ypr(yaw, pitch, roll)
    keyed = [{"type": "euler", "angles": {"x": r, "y": p, "z": y}} for r, p, y in a]
    check(client, "ros", keyed, q, M)
    ypr = [{"type": "ypr", "yaw": y, "pitch": p, "roll": r} for r, p, y in a]
    check(client, "ros", ypr, q, M)


def test_ros_set_euler_is_another_rotation(client: TestClient) -> None:
    """tf2's setEuler(yaw, pitch, roll) turns about y, x, z: not the preset's ypr, but Euler yxz
    intrinsic, which the service takes spelled out."""
    a = triples(seed=26, middle=1)  # (yaw, pitch, roll); pitch (about x) locks
    q = tf2_set_euler(*a.T)
    rotations = [{"type": "euler", "sequence": "yxz", "frame": "intrinsic",
                  "angles": {"y": y, "x": p, "z": r}} for y, p, r in a]  # fmt: skip
    check(client, "ros", rotations, q, hamilton_matrix(q))
    rpy = wxyz(
        convert(
            client,
            {"preset": "ros", "to": ["quaternion"]},
            [{"type": "ypr", "yaw": y, "pitch": p, "roll": r} for y, p, r in a],
        )
    )
    assert np.abs(same_sign(q, rpy) - rpy).max(axis=1).mean() > 0.1


def px4_quaternion(phi: Array, theta: Array, psi: Array) -> Array:
    """PX4 matrix::Quaternion(const Euler &), (w, x, y, z): 3-2-1, body -> NED."""
    c1, s1 = cos(phi / 2), sin(phi / 2)
    c2, s2 = cos(theta / 2), sin(theta / 2)
    c3, s3 = cos(psi / 2), sin(psi / 2)
    return np.stack([
        c1 * c2 * c3 + s1 * s2 * s3,
        s1 * c2 * c3 - c1 * s2 * s3,
        c1 * s2 * c3 + s1 * c2 * s3,
        c1 * c2 * s3 - s1 * s2 * c3,
    ], axis=-1)  # fmt: skip


def px4_dcm(phi: Array, theta: Array, psi: Array) -> Array:
    """PX4 matrix::Dcm(const Euler &): C_b^n, column vectors."""
    cf, sf, ct, st, cp, sp = cos(phi), sin(phi), cos(theta), sin(theta), cos(psi), sin(psi)
    return np.stack([
        np.stack([ct * cp, -cf * sp + sf * st * cp, sf * sp + cf * st * cp], -1),
        np.stack([ct * sp, cf * cp + sf * st * sp, -sf * cp + cf * st * sp], -1),
        np.stack([-st, sf * ct, cf * ct], -1),
    ], axis=-2)  # fmt: skip


def test_ned_3_2_1(client: TestClient) -> None:
    a = triples(seed=27, middle=1)  # (roll φ, pitch θ, yaw ψ)
    q, M = px4_quaternion(*a.T), px4_dcm(*a.T)
    ypr = [{"type": "ypr", "yaw": y, "pitch": p, "roll": r} for r, p, y in a]
    check(client, "ned", ypr, q, M)
    keyed = [{"type": "euler", "angles": {"x": r, "y": p, "z": y}} for r, p, y in a]
    check(client, "ned", keyed, q, M)
    # the same numbers as ROS setRPY; in ROS's FLU axes the quaternion is (w, x, -y, -z)
    out = convert(client, {"preset": "ned", "output_preset": "ros", "to": ["quaternion"]}, ypr)
    got = wxyz(out)
    assert np.abs(same_sign(q * [1, 1, -1, -1], got) - got).max() < 1e-12


# --- OpenCV ------------------------------------------------------------------------------------


def rodrigues(r: Array) -> Array:
    """cv::Rodrigues: R = cos θ I + (1 - cos θ) k kᵀ + sin θ [k]x, θ = |r|, k = r / θ."""
    theta = np.linalg.norm(r)
    if theta == 0:
        return np.eye(3)
    k = r / theta
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    out: Array = cos(theta) * np.eye(3) + (1 - cos(theta)) * np.outer(k, k) + sin(theta) * K
    return out


def test_opencv_rodrigues_and_camera_axes(client: TestClient) -> None:
    rng = np.random.default_rng(28)
    vectors = rng.normal(size=(150, 3)) * rng.uniform(0, 3, size=(150, 1))
    axis = np.array([0.6, 0.0, 0.8])
    vectors = np.vstack([vectors, np.pi * axis, 1e-9 * axis, np.zeros(3)])
    out = convert(client, {"preset": "opencv", "to": ["matrix", "rotation_vector"]},
                  [{"type": "rotation_vector", "vector": v.tolist()} for v in vectors])  # fmt: skip
    for o, v in zip(out, vectors, strict=True):
        assert np.abs(np.array(o["matrix"]) - rodrigues(v)).max() < 1e-12
    # a camera point (x right, y down, z ahead) in OpenGL's eye space (y up, looking along -z)
    moved = rotate(client, {"preset": "opencv", "output_preset": "opengl"},
                   {"type": "rotation_vector", "vector": [0, 0, 0]})  # fmt: skip
    np.testing.assert_array_equal(moved, np.array(POINTS) * [1, -1, -1])


# --- DirectXMath -------------------------------------------------------------------------------


def xm_quaternion_roll_pitch_yaw(pitch: Array, yaw: Array, roll: Array) -> Array:
    """XMQuaternionRotationRollPitchYaw(Pitch, Yaw, Roll), as (w, x, y, z)."""
    sp, cp = sin(0.5 * pitch), cos(0.5 * pitch)
    sy, cy = sin(0.5 * yaw), cos(0.5 * yaw)
    sr, cr = sin(0.5 * roll), cos(0.5 * roll)
    return np.stack([
        cr * cp * cy + sr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        sr * cp * cy - cr * sp * sy,
    ], axis=-1)  # fmt: skip


def xm_matrix_roll_pitch_yaw(pitch: Array, yaw: Array, roll: Array) -> Array:
    """XMMatrixRotationRollPitchYaw(Pitch, Yaw, Roll): M.m[row][col], row vectors."""
    cp, sp, cy, sy, cr, sr = cos(pitch), sin(pitch), cos(yaw), sin(yaw), cos(roll), sin(roll)
    return np.stack([
        np.stack([cr * cy + sr * sp * sy, sr * cp, sr * sp * cy - cr * sy], -1),
        np.stack([cr * sp * sy - sr * cy, cr * cp, sr * sy + cr * sp * cy], -1),
        np.stack([cp * sy, -sp, cp * cy], -1),
    ], axis=-2)  # fmt: skip


@pytest.mark.parametrize("form", ["ypr", "euler"])
def test_directx_roll_pitch_yaw(client: TestClient, form: str) -> None:
    a = triples(seed=29, middle=0)  # (pitch, yaw, roll): the argument order; pitch locks
    pitch, yaw, roll = a.T
    if form == "ypr":
        rotations = [{"type": "ypr", "yaw": y, "pitch": p, "roll": r} for p, y, r in a]
    else:
        rotations = [{"type": "euler", "angles": {"x": p, "y": y, "z": r}} for p, y, r in a]
    check(client, "directx", rotations, xm_quaternion_roll_pitch_yaw(pitch, yaw, roll),
          xm_matrix_roll_pitch_yaw(pitch, yaw, roll))  # fmt: skip
