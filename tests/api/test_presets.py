"""Presets, output presets, Euler inputs as engines write them, yaw/pitch/roll.

The expected values are written from docs/conventions.md §11 (the engines' own definitions),
with scipy as the oracle: scipy's lowercase sequences are extrinsic, uppercase intrinsic.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation

from ..helpers import post_ok, problem, rotation_distance

# name: (axes, handedness, vectors, sequence, frame, unit, ypr as (yaw, pitch, roll) or None)
EXPECTED = {
    "dxlib": ("RUF", "left", "row", "xyz", "extrinsic", "rad", None),
    "directx": ("RUF", "left", "row", "zxy", "extrinsic", "rad", ("+y", "+x", "+z")),
    "opengl": ("RUB", "right", "column", "xyz", "extrinsic", "rad", None),
    "scipy": ("RUB", "right", "column", "xyz", "extrinsic", "rad", None),
    "ros": ("FLU", "right", "column", "xyz", "extrinsic", "rad", ("+z", "+y", "+x")),
    "unity": ("RUF", "left", "column", "zxy", "extrinsic", "deg", None),
    "unreal": ("FRU", "left", "row", "zyx", "intrinsic", "deg", ("+z", "-y", "-x")),
    "blender": ("RFU", "right", "column", "xyz", "extrinsic", "rad", None),
    "godot": ("RUB", "right", "column", "yxz", "intrinsic", "rad", None),
    "threejs": ("RUB", "right", "column", "xyz", "intrinsic", "rad", None),
    "gltf": ("RUB", "right", "column", "xyz", "extrinsic", "rad", None),
    "babylon": ("RUF", "left", "row", "yxz", "intrinsic", "rad", ("+y", "+x", "+z")),
    "opencv": ("RDF", "right", "column", "xyz", "extrinsic", "rad", None),
    "ned": ("FRD", "right", "column", "zyx", "intrinsic", "rad", ("+z", "+y", "+x")),
}
WITH_YPR = [name for name, e in EXPECTED.items() if e[6] is not None]


def quat(d: dict[str, float]) -> np.ndarray:
    return np.array([d["w"], d["x"], d["y"], d["z"]])


def wxyz(r: Rotation) -> np.ndarray:
    q: np.ndarray = r.as_quat()[..., [3, 0, 1, 2]]
    return q


def scipy_sequence(sequence: str, frame: str) -> str:
    return sequence if frame == "extrinsic" else sequence.upper()


def test_presets_lists_every_preset_with_every_field(client: TestClient) -> None:
    r = client.get("/v1/presets")
    assert r.status_code == 200
    listed = r.json()["presets"]
    assert [p["name"] for p in listed] == list(EXPECTED)
    for p in listed:
        axes, hand, vectors, sequence, frame, unit, ypr = EXPECTED[p["name"]]
        assert (p["axes"], p["handedness"], p["vectors"], p["unit"]) == (axes, hand, vectors, unit)
        assert p["euler"] == {"sequence": sequence, "frame": frame}
        assert p["source"] and p["quaternion"]
        if ypr is None:
            assert "ypr" not in p
        else:
            assert (p["ypr"]["yaw"], p["ypr"]["pitch"], p["ypr"]["roll"]) == ypr
            seq = "".join(a[1] for a in ypr)
            assert p["ypr"]["euler"] == {"sequence": seq, "frame": "intrinsic"}
            assert p["ypr"]["api"] and p["ypr"]["meaning"]


@pytest.mark.parametrize("preset", list(EXPECTED))
def test_each_preset_sets_every_convention(client: TestClient, preset: str) -> None:
    axes, hand, vectors, sequence, frame, unit, _ = EXPECTED[preset]
    conv = post_ok(
        client,
        "/v1/convert",
        {"preset": preset, "rotation": {"type": "cardan", "angles": [0, 0, 0]}},
    )["conventions"]
    euler = {"sequence": sequence, "frame": frame}
    assert conv == {
        "preset": preset,
        "output_preset": preset,
        "axes": axes,
        "output_axes": axes,
        "handedness": hand,
        "output_handedness": hand,
        "vectors": vectors,
        "output_vectors": vectors,
        "unit": unit,
        "output_unit": unit,
        "euler": euler,
        "input_euler": euler,
    }


@pytest.mark.parametrize("preset", list(EXPECTED))
def test_euler_input_takes_the_presets_sequence_and_keyed_angles(
    client: TestClient, preset: str
) -> None:
    """{"type": "euler", "angles": {"x", "y", "z"}} is the preset's Euler rotation with those
    angles about those axes, as engine code writes it (e.g. Quaternion.Euler(x, y, z))."""
    _, _, _, sequence, frame, unit, _ = EXPECTED[preset]
    keyed = {"x": 0.4, "y": -1.1, "z": 2.3}
    degrees = unit == "deg"
    angles = [keyed[a] for a in sequence]
    ref = Rotation.from_euler(scipy_sequence(sequence, frame), angles, degrees=degrees)
    bodies = [
        {"type": "euler", "angles": keyed},
        {"type": "euler", "angles": angles},
        {"type": "euler", "sequence": sequence, "angles": keyed},
        {"type": "euler", "frame": frame, "angles": angles},
        {"type": "euler", "sequence": sequence, "frame": frame, "angles": keyed},
    ]
    for rotation in bodies:  # one at a time (the scalar path) and as a batch
        one = post_ok(
            client, "/v1/convert", {"preset": preset, "rotation": rotation, "to": ["quaternion"]}
        )
        assert rotation_distance(quat(one["rotation"]["quaternion"]), wxyz(ref)) < 1e-15
    batch = post_ok(
        client, "/v1/convert", {"preset": preset, "rotations": bodies, "to": ["quaternion"]}
    )["rotations"]
    for out in batch:
        assert rotation_distance(quat(out["quaternion"]), wxyz(ref)) < 1e-15


def test_euler_output_also_keys_the_angles_by_axis(client: TestClient) -> None:
    out = post_ok(
        client,
        "/v1/convert",
        {
            "preset": "unity",
            "to": ["euler"],
            "rotation": {"type": "euler", "angles": {"x": 10, "y": 20, "z": 30}},
        },
    )
    euler = out["rotation"]["euler"]
    assert euler["sequence"] == "zxy"
    np.testing.assert_allclose(euler["angles"], [30, 10, 20], atol=1e-12)
    assert euler["by_axis"].keys() == {"x", "y", "z"}
    np.testing.assert_allclose([euler["by_axis"][a] for a in "xyz"], [10, 20, 30], atol=1e-12)
    proper = post_ok(
        client,
        "/v1/convert",
        {
            "euler": {"sequence": "zxz", "frame": "extrinsic"},
            "rotation": {"type": "cardan", "angles": [1, 2, 3]},
            "to": ["euler"],
        },
    )
    assert "by_axis" not in proper["rotation"]["euler"]  # z twice: not keyed


def test_keyed_angles_need_a_tait_bryan_sequence(client: TestClient) -> None:
    body = {
        "rotations": [
            {"type": "cardan", "angles": [0, 0, 0]},
            {"type": "euler", "sequence": "zxz", "angles": {"x": 1, "y": 2, "z": 3}},
        ]
    }
    out = problem(client.post("/v1/convert", json=body), 422, "angles-by-axis")
    assert out["errors"][0]["loc"] == ["body", "rotations", 1, "angles"]
    assert "'zxz'" in out["detail"]


@pytest.mark.parametrize("preset", WITH_YPR)
def test_ypr_input_and_output_follow_the_preset(client: TestClient, preset: str) -> None:
    """ypr = the intrinsic turns yaw, pitch, roll about the preset's signed axes."""
    _, _, _, _, _, unit, ypr = EXPECTED[preset]
    assert ypr is not None
    degrees = unit == "deg"
    rng = np.random.default_rng(11)
    scale = 180 / np.pi if degrees else 1.0
    triples = rng.uniform(-1.5, 1.5, size=(20, 3)) * scale
    sequence = "".join(a[1] for a in ypr).upper()
    signs = np.array([-1.0 if a[0] == "-" else 1.0 for a in ypr])
    ref = Rotation.from_euler(sequence, triples * signs, degrees=degrees)
    rotations = [{"type": "ypr", "yaw": a, "pitch": b, "roll": c} for a, b, c in triples]
    out = post_ok(
        client,
        "/v1/convert",
        {"preset": preset, "rotations": rotations, "to": ["quaternion", "ypr"]},
    )["rotations"]
    q = np.array([quat(o["quaternion"]) for o in out])
    assert rotation_distance(q, wxyz(ref)).max() < 1e-12
    back = np.array([[o["ypr"]["yaw"], o["ypr"]["pitch"], o["ypr"]["roll"]] for o in out])
    np.testing.assert_allclose(back, triples, atol=1e-12 * scale)
    assert not any(o["ypr"]["gimbal_lock"] for o in out)
    one = post_ok(
        client,
        "/v1/convert",
        {"preset": preset, "rotation": rotations[0], "to": ["quaternion", "ypr"]},
    )["rotation"]
    assert one == out[0]  # the scalar path gives the same numbers


def test_ypr_gimbal_lock_is_flagged(client: TestClient) -> None:
    out = post_ok(
        client,
        "/v1/convert",
        {
            "preset": "unreal",
            "to": ["ypr"],
            "rotation": {"type": "ypr", "yaw": 10, "pitch": 90, "roll": 20},
        },
    )
    ypr = out["rotation"]["ypr"]
    assert ypr["gimbal_lock"] is True and ypr["roll"] == 0.0
    assert ypr["pitch"] == pytest.approx(90, abs=1e-9)
    assert ypr["yaw"] == pytest.approx(10 - 20, abs=1e-9)  # only yaw - roll is determined


def test_directx_yaw_pitch_roll_needs_no_sequence(client: TestClient) -> None:
    """The issue's example: the directx preset knows what yaw, pitch and roll are."""
    yaw, pitch, roll = 0.3, 0.2, 0.1
    given = post_ok(
        client,
        "/v1/convert",
        {
            "preset": "directx",
            "to": ["matrix"],
            "rotation": {"type": "ypr", "yaw": yaw, "pitch": pitch, "roll": roll},
        },
    )
    spelled = post_ok(
        client,
        "/v1/convert",
        {
            "preset": "directx",
            "to": ["matrix"],
            "rotation": {
                "type": "euler",
                "sequence": "zxy",
                "frame": "extrinsic",
                "angles": [roll, pitch, yaw],
            },
        },
    )
    np.testing.assert_allclose(
        given["rotation"]["matrix"], spelled["rotation"]["matrix"], atol=1e-15
    )


@pytest.mark.parametrize("preset", [p for p in EXPECTED if p not in WITH_YPR])
def test_no_ypr_names_the_presets_that_have_one(client: TestClient, preset: str) -> None:
    r = client.post(
        "/v1/convert",
        json={"preset": preset, "rotation": {"type": "ypr", "yaw": 1, "pitch": 0, "roll": 0}},
    )
    out = problem(r, 422, "no-ypr")
    assert out["errors"][0]["loc"] == ["body", "rotation"]
    assert f"'{preset}'" in out["detail"] and all(p in out["detail"] for p in WITH_YPR)
    r = client.post(
        "/v1/convert",
        json={
            "preset": "unreal",
            "output_preset": preset,
            "rotation": {"type": "cardan", "angles": [0, 0, 0]},
            "to": ["quaternion", "ypr"],
        },
    )
    out = problem(r, 422, "no-ypr")
    assert out["errors"][0]["loc"] == ["body", "to", 1]
    # the default `to` is every form the output preset can give
    default = post_ok(
        client,
        "/v1/convert",
        {"output_preset": preset, "rotation": {"type": "cardan", "angles": [0, 0, 0]}},
    )
    assert "ypr" not in default["rotation"] and "quaternion" in default["rotation"]


def test_default_to_includes_ypr_where_defined(client: TestClient) -> None:
    out = post_ok(
        client,
        "/v1/convert",
        {
            "preset": "ros",
            "rotations": [{"type": "ypr", "yaw": 0.1, "pitch": 0.2, "roll": 0.3}] * 2,
        },
    )
    for rotation in out["rotations"]:
        assert set(rotation) == {
            "quaternion",
            "matrix",
            "cardan",
            "euler",
            "axis_angle",
            "rotation_vector",
            "ypr",
            "mrp",
        }  # and no davenport: the request gives no axes for it


def test_output_preset_sets_the_outputs_conventions(client: TestClient) -> None:
    """Unity in, Unreal out: axes, vectors, unit, Euler and ypr of the output from Unreal."""
    body = {
        "preset": "unity",
        "output_preset": "unreal",
        "to": ["matrix", "euler", "ypr"],
        "rotation": {"type": "euler", "angles": {"x": 10, "y": 20, "z": 30}},
    }
    out = post_ok(client, "/v1/convert", body)
    conv = out["conventions"]
    assert (conv["axes"], conv["output_axes"]) == ("RUF", "FRU")
    assert (conv["vectors"], conv["output_vectors"]) == ("column", "row")
    assert conv["euler"] == {"sequence": "zyx", "frame": "intrinsic"}
    assert conv["input_euler"] == {"sequence": "zxy", "frame": "extrinsic"}
    # Unity's Quaternion.Euler(10, 20, 30) in Unreal's axes (x forward = Unity z, y right =
    # Unity x, z up = Unity y), as Unreal's row matrix
    R_unity = Rotation.from_euler("zxy", [30, 10, 20], degrees=True).as_matrix()
    P = np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_allclose(out["rotation"]["matrix"], (P @ R_unity @ P.T).T, atol=1e-15)
    # FRotator(Pitch, Yaw, Roll) of it: yaw +z, pitch -y, roll -x, intrinsic z, y', x''
    ypr = out["rotation"]["ypr"]
    back = Rotation.from_euler("ZYX", [ypr["yaw"], -ypr["pitch"], -ypr["roll"]], degrees=True)
    np.testing.assert_allclose(back.as_matrix(), P @ R_unity @ P.T, atol=1e-14)
    # explicit fields still win over the output preset
    body |= {
        "output_vectors": "column",
        "output_unit": "rad",
        "euler": {"sequence": "xyz", "frame": "extrinsic"},
    }
    conv = post_ok(client, "/v1/convert", body)["conventions"]
    assert (conv["output_vectors"], conv["output_unit"]) == ("column", "rad")
    assert conv["euler"] == {"sequence": "xyz", "frame": "extrinsic"}


@pytest.mark.parametrize(
    ("body", "unit", "output_unit", "vectors", "output_vectors"),
    [
        ({"preset": "unity"}, "deg", "deg", "column", "column"),
        ({"preset": "unity", "unit": "rad"}, "rad", "rad", "column", "column"),
        ({"preset": "unity", "output_unit": "rad"}, "deg", "rad", "column", "column"),
        ({"preset": "unity", "output_preset": "blender"}, "deg", "rad", "column", "column"),
        (
            {"preset": "blender", "output_preset": "unity", "unit": "rad"},
            "rad",
            "rad",
            "column",
            "column",
        ),
        ({"vectors": "column", "output_preset": "babylon"}, "rad", "rad", "column", "column"),
        ({"output_preset": "babylon", "output_vectors": "column"}, "rad", "rad", "row", "column"),
    ],
)
def test_output_unit_and_vectors_resolve(
    client: TestClient,
    body: dict[str, Any],
    unit: str,
    output_unit: str,
    vectors: str,
    output_vectors: str,
) -> None:
    out = post_ok(
        client,
        "/v1/convert",
        {
            **body,
            "to": ["axis_angle", "matrix"],
            "rotation": {"type": "axis_angle", "axis": [1, 0, 0], "angle": 1},
        },
    )
    conv = out["conventions"]
    assert (conv["unit"], conv["output_unit"]) == (unit, output_unit)
    assert (conv["vectors"], conv["output_vectors"]) == (vectors, output_vectors)
    radians = np.pi / 180 if unit == "deg" else 1.0
    given = out["rotation"]["axis_angle"]["angle"] * (np.pi / 180 if output_unit == "deg" else 1)
    assert given == pytest.approx(radians, abs=1e-15)
    if conv["axes"] == conv["output_axes"]:
        M = np.array(out["rotation"]["matrix"])
        assert M[2, 1] * (1 if output_vectors == "column" else -1) > 0  # +x turns y to z


def test_matrix_inputs_and_outputs_use_their_own_vector_conventions(client: TestClient) -> None:
    R = Rotation.from_rotvec([0.2, -0.4, 0.9]).as_matrix()
    out = post_ok(
        client,
        "/v1/convert",
        {
            "vectors": "column",
            "output_vectors": "row",
            "rotation": {"type": "matrix", "matrix": R.tolist()},
            "to": ["matrix"],
        },
    )
    np.testing.assert_allclose(out["rotation"]["matrix"], R.T, atol=1e-15)
    M4 = np.eye(4)
    M4[:3, :3], M4[:3, 3] = R, [1, 2, 3]
    out = post_ok(
        client,
        "/v1/transform/inverse",
        {
            "vectors": "column",
            "output_vectors": "row",
            "transform": {"type": "matrix", "matrix": M4.tolist()},
        },
    )
    np.testing.assert_allclose(np.array(out["matrix"]).T, np.linalg.inv(M4), atol=1e-15)
