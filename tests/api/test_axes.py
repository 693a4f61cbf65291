"""`axes` / `output_axes` on every endpoint: every output really is in the output axes.

For each operation the same request is answered twice, with `output_axes` equal to `axes` and
with other axes, and the second answer must be the first re-expressed by P, the signed
permutation between the two systems, written here from the letters (independently of
service.core.axes): points P v, axial vectors det(P) P v, quaternions (w, det(P) P v), matrices
P M Pᵀ, 4x4 transforms diag(P, 1) M diag(Pᵀ, 1), scale factors |P| s, inertia P I Pᵀ; scalars
(angles between rotations, energies, times) unchanged. Proper changes (same handedness) and
mirrors both.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation

from ..helpers import post_ok, problem

# the physical direction of each letter, in the right-handed frame (right, up, back)
DIRECTION = {"R": (1, 0, 0), "L": (-1, 0, 0), "U": (0, 1, 0), "D": (0, -1, 0),
             "B": (0, 0, 1), "F": (0, 0, -1)}  # fmt: skip


def change(source: str, target: str) -> np.ndarray:
    """P with v_target = P v_source."""
    A_source = np.array([DIRECTION[c] for c in source], dtype=float).T
    A_target = np.array([DIRECTION[c] for c in target], dtype=float).T
    P: np.ndarray = A_target.T @ A_source
    return P


Map = Callable[[Any, np.ndarray], Any]


def points(v: Any, P: np.ndarray) -> Any:
    return (np.asarray(v) @ P.T).tolist()


def axial(v: Any, P: np.ndarray) -> Any:
    return (np.linalg.det(P) * np.asarray(v) @ P.T).tolist()


def matrix4(M: Any, P: np.ndarray) -> Any:
    P4 = np.eye(4)
    P4[:3, :3] = P
    return (P4 @ np.asarray(M) @ P4.T).tolist()


def scale(s: Any, P: np.ndarray) -> Any:
    return (np.asarray(s) @ np.abs(P).T).tolist()


def same(v: Any, P: np.ndarray) -> Any:
    return v


def rotation(r: dict[str, Any], P: np.ndarray) -> dict[str, Any]:
    d = np.linalg.det(P)
    out = dict(r)
    if "quaternion" in r:
        q = r["quaternion"]
        v = d * P @ np.array([q["x"], q["y"], q["z"]])
        out["quaternion"] = {"w": q["w"], "x": v[0], "y": v[1], "z": v[2]}
    if "matrix" in r:
        out["matrix"] = (P @ np.asarray(r["matrix"]) @ P.T).tolist()
    if "rotation_vector" in r:
        out["rotation_vector"] = axial(r["rotation_vector"], P)
    if "axis_angle" in r and r["axis_angle"]["angle"] > 0:  # the identity's axis is (1, 0, 0)
        out["axis_angle"] = {"axis": axial(r["axis_angle"]["axis"], P),
                             "angle": r["axis_angle"]["angle"]}  # fmt: skip
    return out


def remap(answer: Any, spec: Any, P: np.ndarray) -> Any:
    """``answer`` with each part re-expressed as ``spec`` says: a map function, a dict of
    specs by key, or a one-item list whose spec applies to every element."""
    if callable(spec):
        return spec(answer, P)
    if isinstance(spec, list):
        return [remap(a, spec[0], P) for a in answer]
    out = dict(answer)
    for key, part in spec.items():
        out[key] = remap(answer[key], part, P)
    return out


def assert_close(got: Any, expected: Any, tol: float = 1e-12, path: str = "") -> None:
    if isinstance(expected, dict):
        assert got.keys() == expected.keys(), path
        for k in expected:
            assert_close(got[k], expected[k], tol, f"{path}.{k}")
    elif isinstance(expected, list):
        assert len(got) == len(expected), path
        for i, (g, e) in enumerate(zip(got, expected, strict=True)):
            assert_close(g, e, tol, f"{path}.{i}")
    elif isinstance(expected, bool | str):
        assert got == expected, path
    else:
        assert abs(got - expected) <= tol * max(1.0, abs(expected)), (path, got, expected)


ROT = {"type": "cardan", "angles": [0.3, -0.5, 1.1]}
ROT2 = {"type": "axis_angle", "axis": [1, 2, -0.5], "angle": 0.7}
TO = ["quaternion", "matrix", "rotation_vector", "axis_angle"]
SRT = {"type": "srt", "scale": [1, 2, 3], "rotation": ROT, "translation": [4, 5, 6]}
PTS = [[1.0, 2.0, 3.0], [-4.0, 0.5, 2.0]]


def row_matrix4() -> list[list[float]]:
    """Scale (1, 2, 3), then ROT2, then translate (4, -5, 6): row convention."""
    R = Rotation.from_rotvec(0.7 * np.array([1, 2, -0.5]) / np.linalg.norm([1, 2, -0.5]))
    M = np.eye(4)
    M[:3, :3] = np.diag([1.0, 2.0, 3.0]) @ R.as_matrix().T
    M[3, :3] = [4, -5, 6]
    out: list[list[float]] = M.tolist()
    return out


def tensor_of(answer: dict[str, Any]) -> np.ndarray:
    """The inertia tensor that principal moments and axes (rows) stand for."""
    axes, moments = np.array(answer["principal_axes"]), np.array(answer["principal_moments"])
    out: np.ndarray = axes.T @ np.diag(moments) @ axes
    return out


RIGID = {"frames": [{"rotation": rotation, "omega_body": axial, "omega_world": axial,
                     "angular_momentum": axial}]}  # fmt: skip

CASES: list[tuple[str, str, dict[str, Any], Any]] = [
    ("convert", "/v1/convert", {"rotation": ROT, "to": TO}, {"rotation": rotation}),
    ("convert-batch", "/v1/convert", {"rotations": [ROT, ROT2], "to": TO},
     {"rotations": [rotation]}),
    ("rotate", "/v1/rotate", {"rotation": ROT, "points": PTS}, {"points": points}),
    ("compose", "/v1/compose", {"rotations": [ROT, ROT2], "to": TO}, {"rotation": rotation}),
    ("compose-body", "/v1/compose", {"rotations": [ROT, ROT2], "frame": "body", "to": TO},
     {"rotation": rotation}),
    ("relative", "/v1/relative", {"start": ROT, "end": ROT2, "to": TO}, {"rotation": rotation}),
    ("transform", "/v1/transform", {k: v for k, v in SRT.items() if k != "type"},
     {"matrix": matrix4}),
    ("transform-column", "/v1/transform",
     {"vectors": "column", **{k: v for k, v in SRT.items() if k != "type"}}, {"matrix": matrix4}),
    ("decompose", "/v1/transform/decompose", {"matrix": row_matrix4(), "to": TO},
     {"scale": scale, "rotation": rotation, "translation": points}),
    ("apply", "/v1/transform/apply", {"transform": SRT, "points": PTS}, {"points": points}),
    ("transform-compose", "/v1/transform/compose",
     {"transforms": [SRT, {"type": "matrix", "matrix": row_matrix4()}]}, {"matrix": matrix4}),
    ("transform-inverse", "/v1/transform/inverse", {"transform": SRT}, {"matrix": matrix4}),
    ("slerp", "/v1/slerp", {"start": ROT, "end": ROT2, "frames": 3, "points": PTS, "to": TO},
     {"frames": [{"rotation": rotation, "points": points}]}),
    ("keyframes", "/v1/keyframes",
     {"method": "spline", "times": [0.5, 1.5], "to": TO,
      "keys": [{"time": 0, "rotation": ROT}, {"time": 1, "rotation": ROT2},
               {"time": 2, "rotation": {"type": "cardan", "angles": [1, 0, -1]}}]},
     {"frames": [{"rotation": rotation, "angular_velocity": axial,
                  "angular_acceleration": axial}]}),
    ("keyframes-body", "/v1/keyframes",
     {"angular_velocity_frame": "body", "times": [0.5], "to": TO,
      "keys": [{"time": 0, "rotation": ROT}, {"time": 1, "rotation": ROT2}]},
     {"frames": [{"rotation": rotation, "angular_velocity": axial}]}),
    ("trajectory", "/v1/trajectory",
     {"points": PTS, "to": TO, "steps": [{"rotation": ROT, "repeat": 2},
                                         {"rotation": ROT2, "repeat": 1, "frame": "body"}]},
     {"frames": [points], "rotations": [rotation]}),
    ("motion", "/v1/motion",
     {"speed": 1.5, "position": [1, 2, 3], "rotation": ROT, "forward": [0.2, 0, -1],
      "turn": ROT2, "steps": 2, "to": TO},
     {"frames": [{"position": points, "rotation": rotation, "matrix": matrix4}]}),
    ("motion-column-body", "/v1/motion",
     {"vectors": "column", "frame": "body", "speed": 1.5, "turn": ROT2, "steps": 2, "to": TO},
     {"frames": [{"position": points, "rotation": rotation, "matrix": matrix4}]}),
    ("integrate", "/v1/integrate",
     {"omega": [0.1, 0.2, 0.3], "dt": 0.5, "steps": 2, "rotation": ROT, "to": TO},
     {"frames": [{"rotation": rotation}]}),
    ("integrate-body-segments", "/v1/integrate",
     {"frame": "body", "dt": 0.5, "rotation": ROT, "to": TO,
      "segments": [{"omega": [0.1, 0.2, 0.3], "steps": 2}, {"omega": [0, -1, 0], "steps": 1}]},
     {"frames": [{"rotation": rotation}]}),
    ("rigid-body-moments", "/v1/rigid-body",
     {"inertia": [1, 2, 3], "omega": [0.1, 1, 0.2], "dt": 0.01, "steps": 3, "rotation": ROT,
      "to": TO}, RIGID),
    ("rigid-body-tensor", "/v1/rigid-body",
     {"inertia": [[2, 0.1, 0], [0.1, 1.5, 0], [0, 0, 1]], "omega": [0, 0.5, 2],
      "omega_frame": "world", "dt": 0.01, "steps": 3, "rotation": ROT2, "to": TO}, RIGID),
]  # fmt: skip

CHANGES = [("RUF", "FRU"), ("RUF", "RFU"), ("FLU", "RDF"), ("RUB", "FRD")]


@pytest.mark.parametrize(("source", "target"), CHANGES, ids=[f"{s}-{t}" for s, t in CHANGES])
@pytest.mark.parametrize(("name", "path", "body", "spec"), CASES, ids=[c[0] for c in CASES])
def test_every_output_is_in_the_output_axes(
    client: TestClient, name: str, path: str, body: dict[str, Any], spec: Any, source: str,
    target: str,
) -> None:  # fmt: skip
    P = change(source, target)
    base = post_ok(client, path, {**body, "axes": source})
    moved = post_ok(client, path, {**body, "axes": source, "output_axes": target})
    assert moved["conventions"]["axes"] == source
    assert moved["conventions"]["output_axes"] == target
    base.pop("conventions")
    moved.pop("conventions")
    tol = 1e-12
    if path == "/v1/rigid-body":  # principal axes have no sign of their own: compare tensors
        np.testing.assert_allclose(tensor_of(moved), P @ tensor_of(base) @ P.T, atol=1e-12)
        for key in ("principal_axes", "principal_moments"):
            base.pop(key), moved.pop(key)
        # The splitting turns about the principal axes in an order set by their indices, so
        # axes that permute them non-cyclically take the other order: the same solution to
        # within the integrator's own error (fourth order: 1.1e-13 at this dt, 1e-8 at 0.1).
        tol = 1e-11
    assert_close(moved, remap(base, spec, P), tol)


def test_angles_are_recomputed_in_the_output_axes(client: TestClient) -> None:
    """Cardan, Euler and ypr outputs are the angles of the re-expressed rotation."""
    body = {"preset": "ros", "output_axes": "RFU", "rotation": ROT2,
            "to": ["quaternion", "cardan", "euler", "ypr"]}  # fmt: skip
    out = post_ok(client, "/v1/convert", body)["rotation"]
    q = out["quaternion"]
    moved = Rotation.from_quat([q["x"], q["y"], q["z"], q["w"]])
    for angles, seq in ((out["cardan"]["angles"], "xyz"), (out["euler"]["angles"], "xyz")):
        assert (Rotation.from_euler(seq, angles).inv() * moved).magnitude() < 1e-12
    ypr = out["ypr"]  # ROS: yaw about z, pitch about y, roll about x, intrinsic
    back = Rotation.from_euler("ZYX", [ypr["yaw"], ypr["pitch"], ypr["roll"]])
    assert (back.inv() * moved).magnitude() < 1e-12
    # and the re-expressed rotation is P R Pᵀ of the input one
    R = Rotation.from_rotvec(0.7 * np.array([1, 2, -0.5]) / np.linalg.norm([1, 2, -0.5]))
    P = change("FLU", "RFU")
    np.testing.assert_allclose(moved.as_matrix(), P @ R.as_matrix() @ P.T, atol=1e-15)


@pytest.mark.parametrize(
    ("body", "loc"),
    [
        ({"axes": "RUU"}, ["body", "axes"]),
        ({"output_axes": "FBU"}, ["body", "output_axes"]),
        ({"axes": "XYZ"}, ["body", "axes"]),
    ],
)
def test_invalid_axes_say_which_pair_repeats(
    client: TestClient, body: dict[str, Any], loc: list[str]
) -> None:
    r = client.post("/v1/rotate", json={**body, "rotation": ROT, "points": PTS})
    out = problem(r, 422, "invalid-axes")
    assert out["errors"][0]["loc"] == loc
    system = body.get("axes", body.get("output_axes"))
    assert system in out["detail"]
    if system == "RUU":
        assert "uses the pair U/D twice" in out["detail"]
    if system == "FBU":
        assert "uses the pair F/B twice ('F' and 'B')" in out["detail"]


@pytest.mark.parametrize(
    ("body", "field", "values"),
    [
        ({"axes": "RUB", "handedness": "left"}, "handedness", ("'left'", "'RUB'")),
        ({"axes": "FRU", "handedness": "right"}, "handedness", ("'right'", "'FRU'")),
        ({"output_axes": "RFU", "output_handedness": "left"}, "output_handedness",
         ("'left'", "'RFU'")),
    ],
)  # fmt: skip
def test_handedness_that_disagrees_with_axes_is_refused_with_both_values(
    client: TestClient, body: dict[str, Any], field: str, values: tuple[str, str]
) -> None:
    r = client.post("/v1/convert", json={**body, "rotation": ROT})
    out = problem(r, 422, "conflicting-handedness")
    assert out["errors"][0]["loc"] == ["body", field]
    assert all(v in out["detail"] for v in values)


@pytest.mark.parametrize(
    ("body", "axes", "output_axes"),
    [
        ({}, "RUF", "RUF"),
        ({"handedness": "right"}, "RUB", "RUB"),  # shorthand
        ({"handedness": "left", "output_handedness": "right"}, "RUF", "RUB"),  # part 1's mirror
        ({"axes": "RUB", "handedness": "right"}, "RUB", "RUB"),  # agreeing: fine
        ({"preset": "blender", "handedness": "right"}, "RFU", "RFU"),  # the preset's kept
        ({"preset": "blender", "handedness": "left"}, "RUF", "RUF"),  # the shorthand wins
        ({"preset": "blender", "output_handedness": "left"}, "RFU", "RUF"),
        ({"preset": "unity", "output_preset": "unreal"}, "RUF", "FRU"),
        ({"preset": "unity", "output_preset": "unreal", "output_axes": "RUB"}, "RUF", "RUB"),
        ({"axes": "FLU", "output_preset": "blender"}, "FLU", "RFU"),
        ({"preset": "ned", "output_handedness": "left"}, "FRD", "RUF"),
    ],
)
def test_axes_resolve_from_fields_shorthand_and_presets(
    client: TestClient, body: dict[str, Any], axes: str, output_axes: str
) -> None:
    conv = post_ok(client, "/v1/convert", {**body, "rotation": ROT})["conventions"]
    assert (conv["axes"], conv["output_axes"]) == (axes, output_axes)
    hands = {"RUF": "left", "RUB": "right", "RFU": "right", "FRU": "left", "FLU": "right",
             "FRD": "right"}  # fmt: skip
    assert (conv["handedness"], conv["output_handedness"]) == (hands[axes], hands[output_axes])
