"""POST /v1/trajectory, /v1/motion, /v1/integrate and /v1/rigid-body."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation

from service.config import Settings
from service.main import create_app

from ..core.test_document import expected_figure_1, radtomat
from ..helpers import (
    mirror_axial,
    mirror_points,
    mirror_quaternion,
    post_ok,
    problem,
    rotation_distance,
)

PI = np.pi
TENTH = {"type": "axis_angle", "angle": PI / 10}
FIGURE_1 = {
    "points": [[1, 0, 0]],
    "steps": [
        {"rotation": {**TENTH, "axis": [0, 0, 1]}, "repeat": 10},
        {"rotation": {**TENTH, "axis": [0, 1, 0]}, "repeat": 10},
    ],
}
CONVENTIONS = {"handedness": "left", "output_handedness": "right"}


@pytest.fixture(scope="module")
def tiny() -> Iterator[TestClient]:
    limits = Settings(max_rotations=3, max_frames=25, max_frame_points=50, max_steps=100)
    with TestClient(create_app(limits)) as c:
        yield c


def quats(frames: list[dict[str, Any]]) -> np.ndarray:
    return np.array([[f["rotation"]["quaternion"][k] for k in "wxyz"] for f in frames])


def located(response: Any, status: int, type_: str) -> list[Any]:
    loc: list[Any] = problem(response, status, type_)["errors"][0]["loc"]
    return loc


# --- /v1/trajectory ---------------------------------------------------------------------------


@pytest.mark.parametrize("method", ["quaternion", "matrix"])
def test_trajectory_reproduces_figure_1(client: TestClient, method: str) -> None:
    out = post_ok(client, "/v1/trajectory", {**FIGURE_1, "method": method})
    frames = np.array(out["frames"])
    assert frames.shape == (21, 1, 3)
    np.testing.assert_allclose(frames[:, 0], expected_figure_1(), rtol=0, atol=1e-12)
    np.testing.assert_allclose(frames[15, 0], [0, 0, 1], atol=1e-15)
    assert out["method"] == method
    assert out["step_frames"] == ["world", "world"]
    assert "rotations" not in out


def test_trajectory_default_method_and_agreement(client: TestClient) -> None:
    a = post_ok(client, "/v1/trajectory", FIGURE_1)
    b = post_ok(client, "/v1/trajectory", {**FIGURE_1, "method": "matrix"})
    assert a["method"] == "quaternion"
    assert np.abs(np.array(a["frames"]) - np.array(b["frames"])).max() < 1e-15


@pytest.mark.parametrize("method", ["quaternion", "matrix"])
def test_trajectory_about_body_axes(client: TestClient, method: str) -> None:
    steps = [
        {"rotation": {"type": "cardan", "angles": [0, 0, 45]}, "repeat": 2},
        {
            "rotation": {"type": "axis_angle", "axis": [1, 0, 0], "angle": 30},
            "repeat": 3,
            "frame": "body",
        },
    ]
    points = [[1, 0, 0], [0, 1, 0], [0.3, -0.2, 2]]
    body = {"unit": "deg", "points": points, "steps": steps, "method": method, "to": ["quaternion"]}
    out = post_ok(client, "/v1/trajectory", body)
    assert out["step_frames"] == ["world", "body"]
    q = np.array([[r["quaternion"][k] for k in "wxyz"] for r in out["rotations"]])
    assert q.shape == (6, 4)
    # Z by 90°, then X by 90° about the axes as they were turned: intrinsic "zx"
    final = Rotation.from_euler("ZX", [90, 90], degrees=True)
    assert rotation_distance(q[-1], final.as_quat()[[3, 0, 1, 2]]) < 1e-12
    np.testing.assert_allclose(out["frames"][-1], final.apply(points), atol=1e-12)
    # the same answer from /v1/compose with every step about the body axes
    composed = post_ok(
        client,
        "/v1/compose",
        {
            "unit": "deg",
            "frame": "body",
            "to": ["quaternion"],
            "rotations": [steps[0]["rotation"]] * 2 + [steps[1]["rotation"]] * 3,
        },
    )
    c = composed["rotation"]["quaternion"]
    assert rotation_distance(q[-1], np.array([c[k] for k in "wxyz"])) < 1e-12


def test_trajectory_across_handedness_mirrors_points(client: TestClient) -> None:
    left = post_ok(client, "/v1/trajectory", {**FIGURE_1, "points": [[1, 0.5, 0.25]]})
    right = post_ok(
        client, "/v1/trajectory", {**FIGURE_1, **CONVENTIONS, "points": [[1, 0.5, 0.25]]}
    )
    np.testing.assert_allclose(right["frames"], mirror_points(np.array(left["frames"])), atol=1e-15)
    assert right["conventions"]["output_handedness"] == "right"


def test_trajectory_limits(tiny: TestClient) -> None:
    step = {"rotation": {"type": "cardan", "angles": [0, 0, 0.1]}, "repeat": 12}
    assert tiny.post("/v1/trajectory", json={"points": [[1, 0, 0]] * 2, "steps": [step] * 2})
    r = tiny.post("/v1/trajectory", json={"points": [[1, 0, 0]], "steps": [step, step, step]})
    assert located(r, 413, "limit-exceeded") == ["body", "steps"]  # 37 frames > 25
    r = tiny.post("/v1/trajectory", json={"points": [[1, 0, 0]] * 3, "steps": [step] * 2})
    assert located(r, 413, "limit-exceeded") == ["body", "points"]  # 75 frame points > 50
    few = {**step, "repeat": 0}
    r = tiny.post("/v1/trajectory", json={"points": [], "steps": [few] * 4})
    assert located(r, 413, "limit-exceeded") == ["body", "steps"]  # 4 steps > 3


@pytest.mark.parametrize(
    ("step", "status", "type_", "loc"),
    [
        (
            {"rotation": {"type": "cardan", "angles": [0, 0, 1]}, "repeat": -1},
            422,
            "validation-error",
            ["repeat"],
        ),
        (
            {"rotation": {"type": "cardan", "angles": [0, 0, 1]}, "repeat": 1.5},
            422,
            "validation-error",
            ["repeat"],
        ),
        (
            {"rotation": {"type": "cardan", "angles": [0, 0, 1]}},
            422,
            "validation-error",
            ["repeat"],
        ),
        (
            {"rotation": {"type": "axis_angle", "axis": [0, 0, 0], "angle": 1}, "repeat": 1},
            422,
            "zero-norm",
            ["rotation", "axis"],
        ),
        (
            {"rotation": {"type": "cardan", "angles": [0, 0, 1]}, "repeat": 1, "frame": "local"},
            422,
            "validation-error",
            ["frame"],
        ),
    ],
)
def test_trajectory_bad_steps(
    client: TestClient, step: dict[str, Any], status: int, type_: str, loc: list[Any]
) -> None:
    good = {"rotation": {"type": "cardan", "angles": [0, 0, 1]}, "repeat": 1}
    r = client.post("/v1/trajectory", json={"points": [[1, 0, 0]], "steps": [good, step]})
    assert located(r, status, type_) == ["body", "steps", 1, *loc]


def test_trajectory_needs_steps(client: TestClient) -> None:
    r = client.post("/v1/trajectory", json={"points": [[1, 0, 0]], "steps": []})
    assert located(r, 422, "validation-error") == ["body", "steps"]


# --- /v1/motion -------------------------------------------------------------------------------


def test_motion_sample_1(client: TestClient) -> None:
    v, r, n = 1.0, 0.05, 40
    body = {
        "speed": v,
        "turn": {"type": "cardan", "angles": [0, r, 0]},
        "steps": n,
        "to": ["quaternion", "cardan"],
    }
    out = post_ok(client, "/v1/motion", body)
    assert len(out["frames"]) == n + 1 and out["frame"] == "world"
    psi = np.arange(n + 1) * r
    step = np.stack([-v * np.sin(psi), 0 * psi, -v * np.cos(psi)], axis=1)
    expected = np.concatenate([np.zeros((1, 3)), np.cumsum(step[:-1], axis=0)])
    np.testing.assert_allclose([f["position"] for f in out["frames"]], expected, atol=1e-12)
    cardan = Rotation.from_euler("xyz", np.stack([0 * psi, psi, 0 * psi], axis=1))
    assert rotation_distance(quats(out["frames"]), cardan.as_quat()[:, [3, 0, 1, 2]]).max() < 1e-13
    angles = np.array([f["rotation"]["cardan"]["angles"] for f in out["frames"][:31]])
    np.testing.assert_allclose(angles, np.stack([0 * psi, psi, 0 * psi], axis=1)[:31], atol=1e-12)


@pytest.mark.parametrize("vectors", ["row", "column"])
def test_motion_sample_2_with_the_world_y_axis(client: TestClient, vectors: str) -> None:
    """Sample2.cpp: FrontV = 10, Axis = (0, 1, 0), rot = 0.05, from the origin."""
    n, rot = 30, 0.05
    body = {
        "vectors": vectors,
        "speed": 10,
        "steps": n,
        "to": ["quaternion"],
        "turn": {"type": "axis_angle", "axis": [0, 1, 0], "angle": rot},
    }
    frames = post_ok(client, "/v1/motion", body)["frames"]
    M = np.eye(4)
    for k, frame in enumerate(frames):
        got = np.array(frame["matrix"])
        np.testing.assert_allclose(got if vectors == "row" else got.T, M, rtol=0, atol=1e-12)
        np.testing.assert_allclose(frame["position"], M[3, :3], atol=1e-12)
        about_y = np.array([np.cos(k * rot / 2), 0, np.sin(k * rot / 2), 0])
        assert rotation_distance(quats([frame])[0], about_y) < 1e-14
        forward = np.array([0.0, 0.0, -1.0]) @ M[:3, :3]
        pos = M[3, :3] + 10 * forward
        M[:3, :3] = M[:3, :3] @ radtomat(rot, [0, 1, 0])
        M[3, :3] = pos


def test_motion_from_a_pose_about_body_axes(client: TestClient) -> None:
    body = {
        "position": [1, 2, 3],
        "rotation": {"type": "cardan", "angles": [0.2, 0.3, 0.4]},
        "forward": [0, 0, 2],
        "speed": 0.5,
        "frame": "body",
        "steps": 4,
        "turn": {"type": "rotation_vector", "vector": [0.1, 0, 0]},
        "to": ["quaternion"],
    }
    frames = post_ok(client, "/v1/motion", body)["frames"]
    start = Rotation.from_euler("xyz", [0.2, 0.3, 0.4])
    pos = np.array([1.0, 2, 3])
    for k, frame in enumerate(frames):
        rot = start * Rotation.from_rotvec([0.1 * k, 0, 0])
        assert rotation_distance(quats([frame])[0], rot.as_quat()[[3, 0, 1, 2]]) < 1e-14
        np.testing.assert_allclose(frame["position"], pos, atol=1e-14)
        pos = pos + 0.5 * rot.apply([0, 0, 1])


def test_motion_across_handedness(client: TestClient) -> None:
    body = {
        "position": [1, 2, 3],
        "rotation": {"type": "cardan", "angles": [0.2, 0.3, 0.4]},
        "forward": [0.3, 0.2, -1],
        "speed": 2,
        "steps": 5,
        "to": ["quaternion"],
        "turn": {"type": "axis_angle", "axis": [1, 2, 3], "angle": 0.2},
    }
    left = post_ok(client, "/v1/motion", body)["frames"]
    right = post_ok(client, "/v1/motion", {**body, **CONVENTIONS})["frames"]
    S = np.diag([1.0, 1.0, -1.0, 1.0])
    for a, b in zip(left, right, strict=True):
        np.testing.assert_allclose(
            b["position"], mirror_points(np.array(a["position"])), atol=1e-14
        )
        np.testing.assert_allclose(b["matrix"], S @ np.array(a["matrix"]) @ S, atol=1e-14)
        mirrored = mirror_quaternion(quats([a])[0])
        assert rotation_distance(quats([b])[0], mirrored) < 1e-15


@pytest.mark.parametrize(
    ("change", "status", "type_", "loc"),
    [
        ({"forward": [0, 0, 0]}, 422, "zero-norm", ["forward"]),
        (
            {"turn": {"type": "axis_angle", "axis": [0, 0, 0], "angle": 1}},
            422,
            "zero-norm",
            ["turn", "axis"],
        ),
        (
            {"rotation": {"type": "quaternion", "w": 0, "x": 0, "y": 0, "z": 0}},
            422,
            "zero-norm",
            ["rotation"],
        ),
        ({"steps": -1}, 422, "validation-error", ["steps"]),
        ({"speed": "fast"}, 422, "validation-error", ["speed"]),
        ({"frame": "model"}, 422, "validation-error", ["frame"]),
        ({"steps": 25}, 413, "limit-exceeded", ["steps"]),  # 26 frames > 25
    ],
)
def test_motion_bad_input(
    tiny: TestClient, change: dict[str, Any], status: int, type_: str, loc: list[Any]
) -> None:
    body = {"speed": 1, "turn": {"type": "cardan", "angles": [0, 0.05, 0]}, "steps": 3, **change}
    assert located(tiny.post("/v1/motion", json=body), status, type_) == ["body", *loc]


# --- /v1/integrate ----------------------------------------------------------------------------


@pytest.mark.parametrize("frame", ["world", "body"])
def test_integrate_constant_omega(client: TestClient, frame: str) -> None:
    omega, dt, n = np.array([10.0, -20.0, 30.0]), 0.05, 40  # degrees per second
    body = {
        "unit": "deg",
        "omega": omega.tolist(),
        "dt": dt,
        "steps": n,
        "frame": frame,
        "rotation": {"type": "cardan", "angles": [10, 20, 30]},
        "to": ["quaternion"],
    }
    out = post_ok(client, "/v1/integrate", body)
    assert out["frame"] == frame
    frames = out["frames"]
    t = np.array([f["t"] for f in frames])
    np.testing.assert_allclose(t, np.arange(n + 1) * dt, rtol=0, atol=0)
    turn = Rotation.from_rotvec(np.deg2rad(omega) * t[:, None])
    start = Rotation.from_euler("xyz", [10, 20, 30], degrees=True)
    expected = turn * start if frame == "world" else start * turn
    assert rotation_distance(quats(frames), expected.as_quat()[:, [3, 0, 1, 2]]).max() < 1e-13


def test_integrate_angle_grows_as_omega_t(client: TestClient) -> None:
    body = {"omega": [0, 0, PI / 2], "dt": 0.25, "steps": 400, "to": ["axis_angle"]}
    frames = post_ok(client, "/v1/integrate", body)["frames"]
    assert frames[4]["rotation"]["axis_angle"] == {
        "axis": [0.0, 0.0, 1.0],
        "angle": pytest.approx(PI / 2, abs=1e-15),
    }
    assert frames[400]["rotation"]["axis_angle"]["angle"] == pytest.approx(0, abs=1e-12)  # 25 turns


def test_integrate_segments_and_every(client: TestClient) -> None:
    body = {
        "unit": "deg",
        "frame": "body",
        "dt": 1.0,
        "every": 2,
        "to": ["quaternion"],
        "segments": [{"omega": [0, 30, 0], "steps": 3}, {"omega": [30, 0, 0], "steps": 3}],
    }
    frames = post_ok(client, "/v1/integrate", body)["frames"]
    assert [f["t"] for f in frames] == [0, 2, 4, 6]
    expected = Rotation.from_euler("YX", [90, 90], degrees=True)
    assert rotation_distance(quats(frames)[-1], expected.as_quat()[[3, 0, 1, 2]]) < 1e-14
    middle = Rotation.from_euler("YX", [90, 30], degrees=True)
    assert rotation_distance(quats(frames)[2], middle.as_quat()[[3, 0, 1, 2]]) < 1e-14


def test_integrate_angular_velocity_mirrors_as_an_axial_vector(client: TestClient) -> None:
    """Across handedness ω maps like a rotation vector, (x, y, z) -> (−x, −y, z), so the
    orientations come out as the mirror images S R S of the left-handed ones."""
    body = {
        "omega": [0.3, -0.2, 0.9],
        "dt": 0.1,
        "steps": 8,
        "to": ["quaternion"],
        "rotation": {"type": "cardan", "angles": [0.1, 0.2, 0.3]},
    }
    left = quats(post_ok(client, "/v1/integrate", body)["frames"])
    right = quats(post_ok(client, "/v1/integrate", {**body, **CONVENTIONS})["frames"])
    assert rotation_distance(right, mirror_quaternion(left)).max() < 1e-15
    # ... which is the right-handed integration of the mirrored ω from the mirrored start
    native = {
        "handedness": "right",
        "omega": [-0.3, 0.2, 0.9],
        "dt": 0.1,
        "steps": 8,
        "to": ["quaternion"],
        "rotation": {"type": "cardan", "angles": [-0.1, -0.2, 0.3]},
    }
    again = quats(post_ok(client, "/v1/integrate", native)["frames"])
    assert rotation_distance(again, right).max() < 1e-15


@pytest.mark.parametrize(
    ("body", "status", "type_", "loc"),
    [
        ({"omega": [0, 0, 1], "dt": 0, "steps": 3}, 422, "validation-error", ["dt"]),
        ({"omega": [0, 0, 1], "dt": -0.1, "steps": 3}, 422, "validation-error", ["dt"]),
        ({"omega": [0, 0, 1], "dt": 0.1, "steps": -3}, 422, "validation-error", ["steps"]),
        ({"omega": [0, 0, 1], "dt": 0.1, "steps": 101}, 413, "limit-exceeded", ["steps"]),
        (
            {"segments": [{"omega": [0, 0, 1], "steps": 60}] * 2, "dt": 0.1},
            413,
            "limit-exceeded",
            ["segments"],
        ),
        ({"segments": [], "dt": 0.1}, 422, "validation-error", ["segments"]),
        (
            {"segments": [{"omega": [0, 0, 1], "steps": 1}], "omega": [0, 0, 1], "dt": 0.1},
            422,
            "validation-error",
            ["omega"],
        ),
        (
            {"omega": [0, 0, 1], "dt": 0.1, "steps": 3, "every": 0},
            422,
            "validation-error",
            ["every"],
        ),
        ({"omega": [0, 0, 1], "dt": 0.1}, 422, "validation-error", ["steps"]),
    ],
)
def test_integrate_bad_input(
    tiny: TestClient, body: dict[str, Any], status: int, type_: str, loc: list[Any]
) -> None:
    assert located(tiny.post("/v1/integrate", json=body), status, type_) == ["body", *loc]


def test_integrate_overflow_is_a_4xx(client: TestClient) -> None:
    r = client.post("/v1/integrate", json={"omega": [1e300, 0, 0], "dt": 1e300, "steps": 2})
    assert r.status_code == 422, r.text
    assert r.headers["content-type"] == "application/problem+json"


# --- /v1/rigid-body ---------------------------------------------------------------------------


def test_rigid_body_conservation_over_10000_steps(client: TestClient) -> None:
    omega = np.array([0.3, -0.5, 1.0])
    dt = 0.01 * 2 * PI / np.linalg.norm(omega)
    body = {
        "inertia": [[2, 0.3, 0.1], [0.3, 1.5, -0.2], [0.1, -0.2, 1]],
        "omega": omega.tolist(),
        "rotation": {"type": "cardan", "angles": [0.1, 0.2, 0.3]},
        "dt": dt,
        "steps": 10_000,
        "every": 1000,
        "to": ["quaternion"],
    }
    out = post_ok(client, "/v1/rigid-body", body)
    frames = out["frames"]
    assert [f["t"] for f in frames] == pytest.approx(np.arange(11) * 1000 * dt, rel=1e-15)
    L = np.array([f["angular_momentum"] for f in frames])
    E = np.array([f["energy"] for f in frames])
    assert np.abs(L - L[0]).max() / np.linalg.norm(L[0]) < 1e-9
    assert np.abs(E / E[0] - 1).max() < 1e-6
    assert out["drift"]["angular_momentum"] < 1e-9 and out["drift"]["energy"] < 1e-6
    tensor = np.array(body["inertia"])
    np.testing.assert_allclose(E[0], 0.5 * omega @ tensor @ omega, rtol=1e-15)
    axes, moments = np.array(out["principal_axes"]), np.array(out["principal_moments"])
    np.testing.assert_allclose(axes.T @ np.diag(moments) @ axes, tensor, atol=1e-14)
    for f in frames:  # ω_world = R ω_body, L = R I ω_body
        R = Rotation.from_quat([f["rotation"]["quaternion"][k] for k in "xyzw"])
        np.testing.assert_allclose(R.apply(f["omega_body"]), f["omega_world"], atol=1e-13)
        np.testing.assert_allclose(
            R.apply(tensor @ f["omega_body"]), f["angular_momentum"], atol=1e-13
        )


def test_rigid_body_tennis_racket(client: TestClient) -> None:
    body = {
        "inertia": [1, 2, 3],
        "omega": [0.001, 1, 0.001],
        "dt": 0.0628,
        "steps": 3000,
        "every": 10,
        "to": ["quaternion"],
    }
    out = post_ok(client, "/v1/rigid-body", body)
    w2 = np.array([f["omega_body"][1] for f in out["frames"]])
    assert w2[0] == 1 and w2.min() < -0.999  # the spin about the intermediate axis reverses
    L = np.array([f["angular_momentum"] for f in out["frames"]])
    np.testing.assert_allclose(L, np.tile(L[0], (len(L), 1)), rtol=0, atol=1e-12)


def test_rigid_body_world_frame_omega_in_degrees(client: TestClient) -> None:
    body = {
        "unit": "deg",
        "inertia": [1, 2, 3],
        "omega": [0, 0, 90],
        "omega_frame": "world",
        "rotation": {"type": "axis_angle", "axis": [1, 0, 0], "angle": 90},
        "dt": 0.5,
        "steps": 2,
        "to": ["axis_angle"],
    }
    frames = post_ok(client, "/v1/rigid-body", body)["frames"]
    # world Z is the body's Y, a principal axis: the spin stays put
    for f in frames:
        np.testing.assert_allclose(f["omega_world"], [0, 0, 90], atol=1e-13)
        np.testing.assert_allclose(f["omega_body"], [0, 90, 0], atol=1e-13)
        np.testing.assert_allclose(f["angular_momentum"], [0, 0, 180], atol=1e-12)
        assert f["energy"] == pytest.approx(0.5 * 2 * (PI / 2) ** 2, rel=1e-15)  # radians
    last = frames[-1]["rotation"]["axis_angle"]
    expected = Rotation.from_rotvec([0, 0, PI / 2]) * Rotation.from_rotvec([PI / 2, 0, 0])
    got = Rotation.from_rotvec(np.deg2rad(last["angle"]) * np.array(last["axis"]))
    assert (got * expected.inv()).magnitude() < 1e-14


def test_rigid_body_across_handedness(client: TestClient) -> None:
    """Mirroring z: orientation S R S, ω and L as axial vectors, the tensor S I S."""
    body = {
        "inertia": [[2, 0.3, 0.1], [0.3, 1.5, -0.2], [0.1, -0.2, 1]],
        "omega": [0.4, 1, -0.7],
        "rotation": {"type": "cardan", "angles": [0.1, 0.2, 0.3]},
        "dt": 0.05,
        "steps": 50,
        "every": 10,
        "to": ["quaternion"],
    }
    left = post_ok(client, "/v1/rigid-body", body)
    right = post_ok(client, "/v1/rigid-body", {**body, **CONVENTIONS})
    a, b = left["frames"], right["frames"]
    assert rotation_distance(quats(b), mirror_quaternion(quats(a))).max() < 1e-13
    for key in ("omega_body", "omega_world", "angular_momentum"):
        got = np.array([f[key] for f in b])
        np.testing.assert_allclose(got, mirror_axial(np.array([f[key] for f in a])), atol=1e-13)
    np.testing.assert_allclose([f["energy"] for f in b], [f["energy"] for f in a], rtol=1e-14)
    np.testing.assert_allclose(right["principal_moments"], left["principal_moments"], rtol=1e-14)


def test_rigid_body_at_rest_has_no_nan(client: TestClient) -> None:
    many = {"inertia": [1, 2, 3], "omega": [0, 1, 0], "dt": 0.1, "steps": 3, "every": 10**30}
    assert [f["t"] for f in post_ok(client, "/v1/rigid-body", many)["frames"]] == [
        0,
        0.30000000000000004,
    ]
    out = post_ok(
        client, "/v1/rigid-body", {"inertia": [1, 2, 3], "omega": [0, 0, 0], "dt": 0.1, "steps": 3}
    )
    assert out["drift"] == {"angular_momentum": 0.0, "energy": 0.0}
    assert len(out["frames"]) == 4


@pytest.mark.parametrize(
    ("change", "status", "type_", "loc"),
    [
        ({"inertia": [1, 0, 3]}, 422, "validation-error", ["inertia", 1]),
        ({"inertia": [1, 2, -3]}, 422, "validation-error", ["inertia", 2]),
        ({"inertia": [[1, 0, 0], [0.5, 1, 0], [0, 0, 1]]}, 422, "invalid-inertia", ["inertia"]),
        ({"inertia": [[1, 0, 0], [0, -1, 0], [0, 0, 1]]}, 422, "invalid-inertia", ["inertia"]),
        (
            {"inertia": [[1, 0, 0], [0, 1, 0], [0, 0, "1"]]},
            422,
            "validation-error",
            ["inertia", 2, 2],
        ),
        ({"inertia": [[1, 0, 0], [0, 1, 0]]}, 422, "validation-error", ["inertia", 2]),
        ({"inertia": [1, 2]}, 422, "validation-error", ["inertia", 2]),
        ({"inertia": [1, 2, 3, 4]}, 422, "validation-error", ["inertia"]),
        ({"dt": 0}, 422, "validation-error", ["dt"]),
        ({"dt": -1}, 422, "validation-error", ["dt"]),
        ({"steps": 101}, 413, "limit-exceeded", ["steps"]),
        ({"steps": -1}, 422, "validation-error", ["steps"]),
        ({"omega_frame": "space"}, 422, "validation-error", ["omega_frame"]),
        ({"omega": [1e300, 0, 0], "inertia": [1e10, 1, 1]}, 422, "non-finite", ["omega"]),
        ({"omega": [1e300, 1e300, 0], "dt": 1e300}, 422, "non-finite", ["dt"]),
        ({"inertia": [1e-300, 1, 2], "omega": [1, 2, 3], "dt": 1e300}, 422, "non-finite", ["dt"]),
        # moments whose inverses overflow: the inertia's fault, not dt's (was blamed on dt)
        (
            {"inertia": [1e-308, 1, 2], "omega": [1, 2, 3], "dt": 1e300},
            422,
            "invalid-inertia",
            ["inertia"],
        ),
        ({"inertia": [5e-324, 1, 2], "omega": [1e300, 2, 3]}, 422, "invalid-inertia", ["inertia"]),
        (
            {"rotation": {"type": "axis_angle", "axis": [0, 0, 0], "angle": 1}},
            422,
            "zero-norm",
            ["rotation", "axis"],
        ),
    ],
)
def test_rigid_body_bad_input(
    tiny: TestClient, change: dict[str, Any], status: int, type_: str, loc: list[Any]
) -> None:
    body = {"inertia": [1, 2, 3], "omega": [0, 0, 1], "dt": 0.1, "steps": 3, **change}
    assert located(tiny.post("/v1/rigid-body", json=body), status, type_) == ["body", *loc]


def test_many_frames_of_no_points(client: TestClient) -> None:
    """Found by schema fuzzing: a long program over an empty point list was a 500."""
    body = {"points": [], "steps": [{"rotation": {"type": "cardan", "angles": [0, 0, 0.1]},
                                     "repeat": 9824}]}  # fmt: skip
    out = post_ok(client, "/v1/trajectory", body)
    assert len(out["frames"]) == 9825
    assert out["frames"][-1] == []


def test_output_frames_are_bounded_before_the_work(tiny: TestClient) -> None:
    # tiny: max_frames 25, max_steps 100
    ok = {"omega": [0, 0, 1], "dt": 0.01, "steps": 100, "every": 4}  # 25 frames after the first
    assert len(post_ok(tiny, "/v1/integrate", ok)["frames"]) == 26
    for path, extra in (("/v1/integrate", {}), ("/v1/rigid-body", {"inertia": [1, 2, 3]})):
        body = {**ok, **extra, "every": 3}
        assert located(tiny.post(path, json=body), 413, "limit-exceeded") == ["body", "every"]


def test_huge_angular_velocities_are_located(client: TestClient) -> None:
    r = client.post("/v1/integrate", json={"omega": [1.7e308, 1.7e308, 0], "dt": 1, "steps": 1})
    assert located(r, 422, "non-finite") == ["body", "dt"]
    r = client.post("/v1/integrate", json={"omega": [1e308, 0, 0], "dt": 10, "steps": 1})
    assert located(r, 422, "non-finite") == ["body", "dt"]
    # |L| = 1e160 (its square overflows) with a finite energy and a tiny turn: a valid run
    body = {
        "inertia": [1e200, 2e200, 3e200],
        "omega": [1e-40, 0, 0],
        "dt": 1.0,
        "steps": 3,
        "to": ["quaternion"],
    }
    out = post_ok(client, "/v1/rigid-body", body)
    assert len(out["frames"]) == 4
