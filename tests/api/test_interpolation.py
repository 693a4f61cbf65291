"""POST /v1/slerp and /v1/keyframes."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation, Slerp

from service.config import Settings
from service.main import create_app

from ..helpers import SettledSpline, problem, random_quaternions, rotation_distance
from ..helpers import post_ok as post

IDENTITY = {"type": "cardan", "angles": [0, 0, 0]}
Z90 = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90}


@pytest.fixture(scope="module")
def tiny_client() -> Iterator[TestClient]:
    settings = Settings(max_frames=10, max_keys=3, max_points=4, max_frame_points=12)
    with TestClient(create_app(settings)) as c:
        yield c


def quats(frames: list[dict[str, Any]]) -> np.ndarray:
    return np.array([[f["rotation"]["quaternion"][k] for k in "wxyz"] for f in frames])


def as_quaternion(q: np.ndarray) -> dict[str, Any]:
    return {"type": "quaternion", **dict(zip("wxyz", map(float, q), strict=True))}


def test_slerp_frames_are_equal_steps(client: TestClient) -> None:
    body = {"unit": "deg", "start": IDENTITY, "end": Z90, "frames": 7, "to": ["axis_angle"]}
    out = post(client, "/v1/slerp", body)
    frames = out["frames"]
    assert [f["t"] for f in frames] == list(np.linspace(0, 1, 7))
    np.testing.assert_allclose([f["angle"] for f in frames], np.arange(7) * 15, atol=1e-12)
    np.testing.assert_allclose([f["rotation"]["axis_angle"]["angle"] for f in frames],
                               np.arange(7) * 15, atol=1e-12)  # fmt: skip
    assert (out["method"], out["path"], out["extrapolation"]) == ("slerp", "shortest", "error")
    assert set(frames[0]) == {"t", "rotation", "angle"}  # no points asked for, none given
    assert set(frames[0]["rotation"]) == {"axis_angle"}
    assert post(client, "/v1/slerp", {**body, "frames": 7.0})["frames"] == frames  # JSON's 7.0


def test_slerp_matches_scipy_at_given_times(client: TestClient) -> None:
    p, q = random_quaternions(2, 21)
    t = [0.0, 0.1, 0.25, 0.5, 0.9, 1.0]
    out = post(client, "/v1/slerp", {"start": as_quaternion(p), "end": as_quaternion(q),
                                     "times": t, "to": ["quaternion"]})  # fmt: skip
    expected = Slerp([0, 1], Rotation.from_quat(np.stack([p, q])[:, [1, 2, 3, 0]]))(t)
    assert (
        rotation_distance(quats(out["frames"]), expected.as_quat()[:, [3, 0, 1, 2]]).max() < 1e-12
    )
    assert [f["t"] for f in out["frames"]] == t


def test_slerp_shortest_and_direct_path(client: TestClient) -> None:
    end = {"type": "quaternion", "w": -np.cos(0.25), "x": 0, "y": 0, "z": -np.sin(0.25)}
    base = {"start": IDENTITY, "end": end, "frames": 3, "to": ["rotation_vector"]}
    short = post(client, "/v1/slerp", base)["frames"]
    np.testing.assert_allclose(short[1]["rotation"]["rotation_vector"], [0, 0, 0.25], atol=1e-15)
    direct = post(client, "/v1/slerp", {**base, "path": "direct"})
    assert direct["path"] == "direct"
    np.testing.assert_allclose(direct["frames"][1]["rotation"]["rotation_vector"],
                               [0, 0, 0.25 - np.pi], atol=1e-14)  # fmt: skip
    np.testing.assert_allclose(direct["frames"][1]["angle"], np.pi - 0.25, atol=1e-14)


def test_a_rotation_and_its_negative_stay_put(client: TestClient) -> None:
    q = np.array([0.5, 0.5, -0.5, 0.5])
    for method in ("slerp", "nlerp"):
        out = post(
            client,
            "/v1/slerp",
            {
                "start": as_quaternion(q),
                "end": as_quaternion(-q),
                "frames": 5,
                "method": method,
                "to": ["quaternion"],
            },
        )
        assert rotation_distance(quats(out["frames"]), np.broadcast_to(q, (5, 4))).max() < 1e-15
        assert max(f["angle"] for f in out["frames"]) == 0
    body = {"start": as_quaternion(q), "end": as_quaternion(-q), "frames": 5,
            "method": "nlerp", "path": "direct"}  # fmt: skip
    error = problem(client.post("/v1/slerp", json=body), 422, "zero-norm")
    assert error["errors"][0]["loc"] == ["body", "path"]


def test_slerp_carries_points(client: TestClient) -> None:
    points = [[1, 0, 0], [0, 2, 3]]
    body = {"unit": "deg", "start": IDENTITY, "end": Z90, "times": [0.5, 1],
            "points": points, "output_handedness": "right", "to": ["quaternion"]}  # fmt: skip
    frames = post(client, "/v1/slerp", body)["frames"]
    for frame, angle in zip(frames, (45, 90), strict=True):
        rotation = {"type": "axis_angle", "axis": [0, 0, 1], "angle": angle}
        rotated = post(client, "/v1/rotate", {"unit": "deg", "rotation": rotation,
                       "points": points, "output_handedness": "right"})["points"]  # fmt: skip
        np.testing.assert_allclose(frame["points"], rotated, atol=1e-15)
    assert post(client, "/v1/slerp", {**body, "points": []})["frames"][0]["points"] == []


def test_cardan_lerp_is_labelled_and_uneven(client: TestClient) -> None:
    body = {"unit": "deg", "frames": 5, "to": ["cardan"], "start": IDENTITY,
            "end": {"type": "cardan", "angles": [90, 90, 0]}}  # fmt: skip
    lerp = post(client, "/v1/slerp", {**body, "method": "cardan_lerp"})
    assert lerp["method"] == "cardan_lerp"
    np.testing.assert_allclose([f["rotation"]["cardan"]["angles"] for f in lerp["frames"]],
                               [[22.5 * k, 22.5 * k, 0] for k in range(5)], atol=1e-12)  # fmt: skip
    steps = np.diff([f["angle"] for f in lerp["frames"]])
    assert steps.max() - steps.min() > 4  # degrees: uneven
    slerp = np.diff([f["angle"] for f in post(client, "/v1/slerp", body)["frames"]])
    np.testing.assert_allclose(slerp, 30, atol=1e-12)  # the same two rotations, 120° apart


@pytest.mark.parametrize(
    ("body", "loc", "type_"),
    [
        ({"frames": 1}, ["body", "frames"], "greater_than_equal"),
        ({"frames": 2.5}, ["body", "frames"], "int_type"),
        ({"frames": "3"}, ["body", "frames"], "int_type"),
        ({"frames": True}, ["body", "frames"], "int_type"),
        ({}, ["body", "frames"], "missing"),
        ({"frames": 3, "times": [0.5]}, ["body", "times"], "one_of"),
        ({"times": []}, ["body", "times"], "too_short"),
        ({"times": [0, "NaN"]}, ["body", "times", 1], "float_type"),
        ({"frames": 3, "method": "spline"}, ["body", "method"], "literal_error"),
        ({"frames": 3, "path": "long"}, ["body", "path"], "literal_error"),
    ],
)
def test_slerp_schema_errors(
    client: TestClient, body: dict[str, Any], loc: list[Any], type_: str
) -> None:
    r = client.post("/v1/slerp", json={"start": IDENTITY, "end": Z90, **body})
    error = problem(r, 422, "validation-error")
    assert error["errors"][0]["loc"] == loc
    assert error["errors"][0]["type"] == type_


def test_slerp_times_out_of_range(client: TestClient) -> None:
    body = {"start": IDENTITY, "end": Z90, "times": [0, 0.5, 1.5, -1], "unit": "deg"}
    error = problem(client.post("/v1/slerp", json=body), 422, "out-of-range")
    assert error["errors"][0]["loc"] == ["body", "times", 2]
    clamped = post(client, "/v1/slerp", {**body, "extrapolation": "clamp"})["frames"]
    assert [f["angle"] for f in clamped] == pytest.approx([0, 45, 90, 0], abs=1e-12)
    extrapolated = post(client, "/v1/slerp", {**body, "extrapolation": "extrapolate"})["frames"]
    assert [f["angle"] for f in extrapolated] == pytest.approx([0, 45, 135, 90], abs=1e-12)


def test_slerp_limits(tiny_client: TestClient) -> None:
    base = {"start": IDENTITY, "end": Z90}
    assert tiny_client.post("/v1/slerp", json={**base, "frames": 10}).is_success
    error = problem(tiny_client.post("/v1/slerp", json={**base, "frames": 11}), 413,
                    "limit-exceeded")  # fmt: skip
    assert error["errors"][0]["loc"] == ["body", "frames"]
    error = problem(tiny_client.post("/v1/slerp", json={**base, "times": [0.5] * 11}), 413,
                    "limit-exceeded")  # fmt: skip
    assert error["errors"][0]["loc"] == ["body", "times"]
    too_many = {**base, "frames": 2, "points": [[0, 0, 0]] * 5}
    error = problem(tiny_client.post("/v1/slerp", json=too_many), 413, "limit-exceeded")
    assert error["errors"][0]["loc"] == ["body", "points"]
    frame_points = {**base, "frames": 4, "points": [[0, 0, 0]] * 4}  # 16 > 12
    error = problem(tiny_client.post("/v1/slerp", json=frame_points), 413, "limit-exceeded")
    assert error["errors"][0]["loc"] == ["body", "points"]


# --- keyframes ------------------------------------------------------------------------------


def keys_of(times: Any, q: np.ndarray) -> list[dict[str, Any]]:
    return [{"time": float(t), "rotation": as_quaternion(k)} for t, k in zip(times, q, strict=True)]


@pytest.mark.parametrize("frame", ["world", "body"])
def test_keyframe_spline_matches_rotation_spline(client: TestClient, frame: str) -> None:
    q = random_quaternions(6, 22)
    times = np.array([0.0, 0.5, 1.7, 2.0, 3.1, 4.0])
    samples = np.linspace(0, 4, 33)
    body = {"preset": "scipy", "keys": keys_of(times, q), "times": samples.tolist(),
            "method": "spline", "to": ["quaternion"], "angular_velocity_frame": frame}  # fmt: skip
    out = post(client, "/v1/keyframes", body)
    spline = SettledSpline(times, Rotation.from_quat(q[:, [1, 2, 3, 0]]))
    expected = spline(samples)
    assert (
        rotation_distance(quats(out["frames"]), expected.as_quat()[:, [3, 0, 1, 2]]).max() < 1e-10
    )
    body_rates = spline(samples, 1)  # scipy reports the body-frame rate
    rates = body_rates if frame == "body" else expected.apply(body_rates)
    np.testing.assert_allclose([f["angular_velocity"] for f in out["frames"]], rates, atol=1e-9)
    assert (out["method"], out["angular_velocity_frame"]) == ("spline", frame)


def test_keyframes_at_a_frame_rate_in_degrees(client: TestClient) -> None:
    body = {"unit": "deg", "frame_rate": 4, "to": ["axis_angle"],
            "keys": [{"time": 1, "rotation": IDENTITY}, {"time": 2, "rotation": Z90}]}  # fmt: skip
    frames = post(client, "/v1/keyframes", body)["frames"]
    assert [f["time"] for f in frames] == [1, 1.25, 1.5, 1.75, 2]
    np.testing.assert_allclose([f["rotation"]["axis_angle"]["angle"] for f in frames],
                               [0, 22.5, 45, 67.5, 90], atol=1e-12)  # fmt: skip
    np.testing.assert_allclose([f["angular_velocity"] for f in frames], [[0, 0, 90]] * 5,
                               atol=1e-12)  # fmt: skip


def test_keyframe_angular_velocity_follows_the_handedness(client: TestClient) -> None:
    turn = {"type": "axis_angle", "axis": [1, 1, 1], "angle": 1}
    keys = [{"time": 0, "rotation": IDENTITY}, {"time": 1, "rotation": turn}]
    left = post(client, "/v1/keyframes", {"keys": keys, "times": [0.5], "to": ["quaternion"]})
    right = post(client, "/v1/keyframes", {"keys": keys, "times": [0.5], "to": ["quaternion"],
                                           "output_handedness": "right"})  # fmt: skip
    w = np.array(left["frames"][0]["angular_velocity"])
    np.testing.assert_allclose(right["frames"][0]["angular_velocity"], w * [-1, -1, 1], atol=1e-15)
    np.testing.assert_allclose(w, np.ones(3) / np.sqrt(3), atol=1e-15)


@pytest.mark.parametrize("method", ["slerp", "nlerp", "spline", "cardan_lerp"])
def test_every_keyframe_method_hits_its_keys(client: TestClient, method: str) -> None:
    q = random_quaternions(4, 23)
    times = [0, 1, 2.5, 3]
    out = post(client, "/v1/keyframes", {"keys": keys_of(times, q), "times": times,
                                         "method": method, "to": ["quaternion"]})  # fmt: skip
    assert rotation_distance(quats(out["frames"]), q).max() < 1e-15


@pytest.mark.parametrize(
    ("body", "status", "type_", "loc"),
    [
        ({"keys": [{"time": 0, "rotation": IDENTITY}], "times": [0]}, 422, "validation-error",
         ["body", "keys"]),
        ({"keys": [{"time": 0, "rotation": IDENTITY}, {"time": 0, "rotation": Z90}],
          "times": [0]}, 422, "invalid-key-times", ["body", "keys", 1, "time"]),
        ({"keys": [{"time": 0, "rotation": IDENTITY}, {"time": 2, "rotation": Z90},
                   {"time": 1, "rotation": Z90}], "frame_rate": 30}, 422, "invalid-key-times",
         ["body", "keys", 2, "time"]),
        ({"keys": [{"time": 0, "rotation": IDENTITY}, {"time": 1, "rotation": Z90}],
          "times": [0.5, 2]}, 422, "out-of-range", ["body", "times", 1]),
        ({"keys": [{"time": 0, "rotation": IDENTITY}, {"time": 1, "rotation": Z90}]}, 422,
         "validation-error", ["body", "times"]),
        ({"keys": [{"time": 0, "rotation": IDENTITY}, {"time": 1, "rotation": Z90}],
          "times": [0], "frame_rate": 2}, 422, "validation-error", ["body", "frame_rate"]),
        ({"keys": [{"time": 0, "rotation": IDENTITY}, {"time": 1, "rotation": Z90}],
          "frame_rate": 0}, 422, "validation-error", ["body", "frame_rate"]),
        ({"keys": [{"time": 0, "rotation": IDENTITY},
                   {"time": 1, "rotation": {"type": "axis_angle", "axis": [0, 0, 0], "angle": 1}}],
          "times": [0]}, 422, "zero-norm", ["body", "keys", 1, "rotation", "axis"]),
        ({"keys": [{"time": 0, "rotation": IDENTITY}, {"rotation": Z90}], "times": [0]}, 422,
         "validation-error", ["body", "keys", 1, "time"]),
        ({"keys": [{"time": 0, "rotation": IDENTITY}, {"time": 1, "rotation": Z90}],
          "frame_rate": 1e300}, 413, "limit-exceeded", ["body", "frame_rate"]),
    ],
)  # fmt: skip
def test_keyframe_errors(
    client: TestClient, body: dict[str, Any], status: int, type_: str, loc: list[Any]
) -> None:
    error = problem(client.post("/v1/keyframes", json=body), status, type_)
    assert error["errors"][0]["loc"] == loc


def test_keyframe_limits(tiny_client: TestClient) -> None:
    keys = [{"time": t, "rotation": IDENTITY} for t in range(4)]
    error = problem(tiny_client.post("/v1/keyframes", json={"keys": keys, "times": [0]}), 413,
                    "limit-exceeded")  # fmt: skip
    assert error["errors"][0]["loc"] == ["body", "keys"]
    body = {"keys": keys[:3], "frame_rate": 4.5}  # 2 s at 4.5 fps: 10 frames, the limit
    assert len(post(tiny_client, "/v1/keyframes", body)["frames"]) == 10
    error = problem(tiny_client.post("/v1/keyframes", json={**body, "frame_rate": 5}), 413,
                    "limit-exceeded")  # fmt: skip
    assert error["errors"][0]["loc"] == ["body", "frame_rate"]


@pytest.mark.parametrize(
    "times", [[0, 5e-324], [0, 1e-300], [-1.7e308, 1.7e308], [0, 1e-160, 1], [1e300, 1.5e300]]
)
def test_extreme_times_are_answered_never_500(client: TestClient, times: list[float]) -> None:
    keys = [{"time": t, "rotation": {"type": "cardan", "angles": [0, 0, 0.5 * i]}}
            for i, t in enumerate(times)]  # fmt: skip
    expected = {"non-finite", "invalid-key-times", "out-of-range", "non-finite-result",
                "spline-diverged"}  # fmt: skip
    for method in ("slerp", "spline", "nlerp", "cardan_lerp"):
        for extrapolation, samples in (("error", [times[0], times[-1]]),
                                       ("extrapolate", [-1e308, times[0], 1e308])):  # fmt: skip
            r = client.post("/v1/keyframes", json={"keys": keys, "method": method, "times":
                            samples, "extrapolation": extrapolation})  # fmt: skip
            assert r.status_code in (200, 422), r.text
            assert "null" not in r.text
            if r.status_code == 422:
                assert r.json()["type"].removeprefix("/problems/") in expected, r.text


def test_an_oscillating_spline_is_refused_at_its_key(client: TestClient) -> None:
    """The issue's example: the rate iteration oscillates and the acceleration jumps ~107 % at
    t = 0.52 (key 2); scipy answers it silently."""
    angles = [(0, 0, 0), (-150, 160, -10), (70, 160, 130), (-160, 0, -170)]
    keys = [{"time": t, "rotation": {"type": "cardan", "angles": a}}
            for t, a in zip([0, 0.02, 0.52, 1.02], angles, strict=True)]  # fmt: skip
    body = {"unit": "deg", "method": "spline", "keys": keys, "times": [0.5]}
    error = problem(client.post("/v1/keyframes", json=body), 422, "spline-diverged")
    assert error["errors"][0]["loc"] == ["body", "keys", 2]


def test_identical_keys_a_hair_apart_are_identity_frames(client: TestClient) -> None:
    keys = [{"time": t, "rotation": IDENTITY} for t in (0, 1e-200, 1)]
    for method in ("slerp", "spline"):
        body = {"method": method, "keys": keys, "times": [0, 1e-200, 0.5, 1], "to": ["quaternion"]}
        out = post(client, "/v1/keyframes", body)
        identity = {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}
        assert [f["rotation"]["quaternion"] for f in out["frames"]] == [identity] * 4
        assert all(f["angular_velocity"] == [0.0, 0.0, 0.0] for f in out["frames"])


@pytest.mark.parametrize("frame", ["world", "body"])
@pytest.mark.parametrize("unit", ["rad", "deg"])
def test_spline_angular_acceleration_matches_scipy(
    client: TestClient, frame: str, unit: str
) -> None:
    q = random_quaternions(6, 24)
    times = np.array([0.0, 0.4, 1.0, 2.2, 2.5, 4.0])
    samples = np.linspace(0, 4, 41)
    body = {"preset": "scipy", "unit": unit, "keys": keys_of(times, q),
            "times": samples.tolist(), "method": "spline", "to": ["quaternion"],
            "angular_velocity_frame": frame}  # fmt: skip
    frames = post(client, "/v1/keyframes", body)["frames"]
    spline = SettledSpline(times, Rotation.from_quat(q[:, [1, 2, 3, 0]]))
    body_acceleration = spline(samples, 2)  # scipy's is the body-frame dω/dt
    expected = body_acceleration if frame == "body" else spline(samples).apply(body_acceleration)
    scale = np.rad2deg(1) if unit == "deg" else 1.0
    got = np.array([f["angular_acceleration"] for f in frames])
    np.testing.assert_allclose(got, expected * scale, atol=1e-9 * scale * np.abs(expected).max())


def test_angular_acceleration_only_for_the_spline_and_zero_outside(client: TestClient) -> None:
    q = random_quaternions(3, 25)
    keys = keys_of([0, 1, 2], q)
    for method in ("slerp", "nlerp", "cardan_lerp"):
        frames = post(client, "/v1/keyframes", {"keys": keys, "times": [0.5], "method": method,
                                                "to": ["quaternion"]})["frames"]  # fmt: skip
        assert "angular_acceleration" not in frames[0]
    for extrapolation in ("clamp", "extrapolate"):
        frames = post(client, "/v1/keyframes", {"keys": keys, "times": [-1, 1.5, 3],
                      "method": "spline", "extrapolation": extrapolation,
                      "to": ["quaternion"]})["frames"]  # fmt: skip
        assert frames[0]["angular_acceleration"] == frames[2]["angular_acceleration"] == [0, 0, 0]
        assert np.abs(frames[1]["angular_acceleration"]).max() > 0


def test_keyframes_carry_points(client: TestClient) -> None:
    points = [[1, 0, 0], [0, 2, 3]]
    keys = [{"time": 0, "rotation": IDENTITY}, {"time": 2, "rotation": Z90}]
    body = {"unit": "deg", "keys": keys, "times": [1, 2], "points": points,
            "output_handedness": "right", "to": ["quaternion"]}  # fmt: skip
    frames = post(client, "/v1/keyframes", body)["frames"]
    for frame, angle in zip(frames, (45, 90), strict=True):
        rotation = {"type": "axis_angle", "axis": [0, 0, 1], "angle": angle}
        rotated = post(client, "/v1/rotate", {"unit": "deg", "rotation": rotation,
                       "points": points, "output_handedness": "right"})["points"]  # fmt: skip
        np.testing.assert_allclose(frame["points"], rotated, atol=1e-15)
    assert post(client, "/v1/keyframes", {**body, "points": []})["frames"][0]["points"] == []
    plain = post(client, "/v1/keyframes", {k: v for k, v in body.items() if k != "points"})
    assert "points" not in plain["frames"][0]


def test_keyframe_points_limits(tiny_client: TestClient) -> None:
    keys = [{"time": 0, "rotation": IDENTITY}, {"time": 1, "rotation": Z90}]
    error = problem(tiny_client.post("/v1/keyframes", json={"keys": keys, "times": [0],
                    "points": [[0, 0, 0]] * 5}), 413, "limit-exceeded")  # fmt: skip
    assert error["errors"][0]["loc"] == ["body", "points"]
    body = {"keys": keys, "frame_rate": 3, "points": [[0, 0, 0]] * 4}  # 4 frames x 4 > 12
    error = problem(tiny_client.post("/v1/keyframes", json=body), 413, "limit-exceeded")
    assert error["errors"][0]["loc"] == ["body", "points"]


def test_keyframe_points_as_binary(client: TestClient) -> None:
    import io
    import json

    points = np.random.default_rng(26).normal(size=(7, 3))
    buffer = io.BytesIO()
    np.save(buffer, points)
    request = {"keys": [{"time": 0, "rotation": IDENTITY}, {"time": 1, "rotation": Z90}],
               "unit": "deg", "frame_rate": 4}  # fmt: skip
    npy = "application/x-npy"
    headers = {"content-type": npy, "accept": npy}
    r = client.post("/v1/keyframes", params={"request": json.dumps(request)},
                    content=buffer.getvalue(), headers=headers)  # fmt: skip
    assert r.status_code == 200, r.text
    got = np.load(io.BytesIO(r.content))
    assert got.shape == (5, 7, 3)
    expected = post(client, "/v1/keyframes", {**request, "points": points.tolist()})["frames"]
    np.testing.assert_array_equal(got, np.array([f["points"] for f in expected]))
