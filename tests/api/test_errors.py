"""Every class of bad input gets a 4xx problem+json whose errors[].loc names the field."""

from __future__ import annotations

from typing import Any

import pytest
from fastapi.testclient import TestClient

from ..helpers import problem

JSON = {"content-type": "application/json"}
Q = '{"type": "quaternion", "w": %s, "x": 0, "y": 0, "z": 0}'


def send(client: TestClient, raw: str | bytes, path: str = "/v1/convert") -> Any:
    return client.post(path, content=raw, headers=JSON)


@pytest.mark.parametrize(
    ("value", "type_"),
    [
        ("NaN", "finite_number"),
        ("Infinity", "finite_number"),
        ("-Infinity", "finite_number"),
        ("1e400", "finite_number"),
        ("-1e400", "finite_number"),
        ("9" * 400, "finite_number"),
        ("true", "float_type"),
        ('"1.0"', "float_type"),
        ("null", "float_type"),
        ("[1]", "float_type"),
    ],
)
def test_non_numbers_and_non_finite_numbers_are_422(
    client: TestClient, value: str, type_: str
) -> None:
    body = problem(send(client, '{"rotation": %s}' % (Q % value)), 422, "validation-error")
    assert body["errors"][0]["loc"] == ["body", "rotation", "w"]
    assert body["errors"][0]["type"] == type_


def test_non_finite_inside_arrays_is_located(client: TestClient) -> None:
    raw = (
        '{"rotation": {"type": "cardan", "angles": [0, 0, 0]}, "points": [[1, 2, 3], [4, NaN, 6]]}'
    )
    body = problem(send(client, raw, "/v1/rotate"), 422, "validation-error")
    assert body["errors"][0]["loc"] == ["body", "points", 1, 1]
    raw = '{"rotation": {"type": "matrix", "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1e999]]}}'
    body = problem(send(client, raw), 422, "validation-error")
    assert body["errors"][0]["loc"] == ["body", "rotation", "matrix", 2, 2]


@pytest.mark.parametrize(
    ("rotation", "loc", "type_"),
    [
        ({"type": "quaternion", "w": 1, "x": 0, "y": 0}, ["body", "rotation", "z"], "missing"),
        ({"type": "quaternion", "w": 1, "x": 0, "y": 0, "z": 0, "v": 1},
         ["body", "rotation", "v"], "extra_forbidden"),
        ({"type": "spinor"}, ["body", "rotation"], "union_tag_invalid"),
        ({"angles": [0, 0, 0]}, ["body", "rotation"], "union_tag_not_found"),
        ({"type": "cardan", "angles": [0, 0]}, ["body", "rotation", "angles", 2], "missing"),
        ({"type": "cardan", "angles": [0, 0, 0, 0]}, ["body", "rotation", "angles"], "too_long"),
        ({"type": "euler", "sequence": "xxy", "frame": "extrinsic", "angles": [0, 0, 0]},
         ["body", "rotation", "sequence"], "literal_error"),
        ({"type": "euler", "sequence": "XYZ", "frame": "extrinsic", "angles": [0, 0, 0]},
         ["body", "rotation", "sequence"], "literal_error"),
        ({"type": "euler", "sequence": "xyz", "frame": "fixed", "angles": [0, 0, 0]},
         ["body", "rotation", "frame"], "literal_error"),
        ({"type": "matrix", "matrix": [[1, 0, 0], [0, 1, 0]]}, ["body", "rotation", "matrix", 2],
         "missing"),
        ({"type": "matrix", "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "orthonormalize": 1},
         ["body", "rotation", "orthonormalize"], "bool_type"),
    ],
)  # fmt: skip
def test_schema_violations_are_located(
    client: TestClient, rotation: dict[str, Any], loc: list[Any], type_: str
) -> None:
    body = problem(client.post("/v1/convert", json={"rotation": rotation}), 422, "validation-error")
    assert body["errors"][0]["loc"] == loc
    assert body["errors"][0]["type"] == type_


def test_tag_named_like_a_field_is_stripped_from_loc(client: TestClient) -> None:
    # the "matrix" tag and the "matrix" field: the path is rotation.matrix.1.0, not matrix.matrix
    rotation = {"type": "matrix", "matrix": [[1, 0, 0], ["x", 1, 0], [0, 0, 1]]}
    body = problem(client.post("/v1/convert", json={"rotations": [rotation]}), 422,
                   "validation-error")  # fmt: skip
    assert body["errors"][0]["loc"] == ["body", "rotations", 0, "matrix", 1, 0]


@pytest.mark.parametrize(
    ("rotation", "type_", "loc"),
    [
        ({"type": "quaternion", "w": 0, "x": 0, "y": 0, "z": 0}, "zero-norm", []),
        ({"type": "quaternion", "w": 5e-324, "x": 0, "y": 0, "z": -5e-324}, "zero-norm", []),
        ({"type": "axis_angle", "axis": [0, 0, 0], "angle": 1}, "zero-norm", ["axis"]),
        ({"type": "matrix", "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}, "improper-rotation",
         ["matrix"]),
        ({"type": "matrix", "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 0]]}, "singular-matrix",
         ["matrix"]),
        ({"type": "matrix", "matrix": [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]}, "not-orthogonal",
         ["matrix"]),
        ({"type": "matrix", "matrix": [[1, 0.5, 0], [0, 1, 0], [0, 0, -1]], "orthonormalize": True},
         "improper-rotation", ["matrix"]),
    ],
)  # fmt: skip
def test_domain_errors_name_the_field_and_batch_item(
    client: TestClient, rotation: dict[str, Any], type_: str, loc: list[str]
) -> None:
    body = problem(client.post("/v1/convert", json={"rotation": rotation}), 422, type_)
    assert body["errors"][0]["loc"] == ["body", "rotation", *loc]
    good = {"type": "cardan", "angles": [0, 0, 0]}
    batch = {"rotations": [good, rotation, good, rotation]}
    body = problem(client.post("/v1/convert", json=batch), 422, type_)
    assert body["errors"][0]["loc"] == ["body", "rotations", 1, *loc]


def test_domain_errors_in_compose_and_relative(client: TestClient) -> None:
    zero = {"type": "axis_angle", "axis": [0, 0, 0], "angle": 1}
    good = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 1}
    body = problem(client.post("/v1/compose", json={"rotations": [good, good, zero]}), 422,
                   "zero-norm")  # fmt: skip
    assert body["errors"][0]["loc"] == ["body", "rotations", 2, "axis"]
    body = problem(client.post("/v1/relative", json={"start": good, "end": zero}), 422,
                   "zero-norm")  # fmt: skip
    assert body["errors"][0]["loc"] == ["body", "end", "axis"]


@pytest.mark.parametrize(
    "raw",
    [b"", b"   ", b"{", b'{"rotation": {"type": "cardan", "angles": [1, 2', b"not json",
     b"[" * 10_000 + b"]" * 10_000, b'{"rotation": ' + b'{"a": ' * 5000 + b"1" + b"}" * 5001],
)  # fmt: skip
def test_malformed_truncated_empty_and_deep_json_are_400(client: TestClient, raw: bytes) -> None:
    body = problem(send(client, raw), 400, "malformed-json")
    assert body["errors"][0]["loc"] == ["body"]


def test_wrong_top_level_json_is_422(client: TestClient) -> None:
    for raw in ("[]", "1", '"x"', "null", "{}"):
        problem(send(client, raw), 422, "validation-error")


@pytest.mark.parametrize("content_type", ["text/plain", "application/x-www-form-urlencoded", None])
def test_wrong_content_type_is_415(client: TestClient, content_type: str | None) -> None:
    headers = {"content-type": content_type} if content_type else {}
    r = client.post("/v1/compose", content=b'{"rotations": []}', headers=headers)
    body = problem(r, 415, "unsupported-media-type")
    assert body["errors"][0]["loc"] == ["header", "content-type"]
    assert r.headers["accept-post"] == "application/json"


def test_json_content_type_with_charset_is_accepted(client: TestClient) -> None:
    r = client.post("/v1/convert", content=b'{"rotation": {"type": "cardan", "angles": [0,0,0]}}',
                    headers={"content-type": "application/json; charset=utf-8"})  # fmt: skip
    assert r.status_code == 200


def test_unknown_route_and_method(client: TestClient) -> None:
    problem(client.get("/v1/nowhere"), 404, "not-found")
    problem(client.post("/v2/convert", json={}), 404, "not-found")
    r = client.get("/v1/convert")
    problem(r, 405, "method-not-allowed")
    assert r.headers["allow"] == "POST"
    r = client.delete("/healthz")
    problem(r, 405, "method-not-allowed")
    assert "GET" in r.headers["allow"]


def test_problem_types_are_documented(client: TestClient) -> None:
    r = client.get("/problems/zero-norm")
    assert r.status_code == 200
    assert r.json()["status"] == 422
    problem(client.get("/problems/no-such-thing"), 404, "not-found")


def test_lists_are_checked_up_to_their_first_bad_item(client: TestClient) -> None:
    points = [[1, 2, 3]] * 5 + [["a", "b", "c"]] * 100
    body = problem(client.post("/v1/rotate", json={"rotation": {"type": "cardan",
                   "angles": [0, 0, 0]}, "points": points}), 422, "validation-error")  # fmt: skip
    assert [e["loc"] for e in body["errors"]] == [["body", "points", 5, i] for i in range(3)]
    assert body["detail"].startswith("3 invalid value(s); first at body.points.5.0")


def test_many_errors_are_capped(client: TestClient) -> None:
    unknown = {f"extra{i}": 0 for i in range(100)}
    request = {"rotation": {"type": "cardan", "angles": [0, 0, 0]}, "points": [], **unknown}
    body = problem(client.post("/v1/rotate", json=request), 422, "validation-error")
    assert [e["loc"] for e in body["errors"]] == [["body", f"extra{i}"] for i in range(20)]
    assert "100 invalid value(s)" in body["detail"]
    assert "(the first 20 are listed)" in body["detail"]


def test_no_stack_traces_or_paths_in_errors(client: TestClient) -> None:
    for r in (send(client, b"{"), send(client, '{"rotation": %s}' % (Q % "0"))):
        assert "Traceback" not in r.text and "/work" not in r.text and ".py" not in r.text


ROT = {"type": "cardan", "angles": [0, 0, 0]}
# A request that triggers each domain error of the core, or None where the schema already
# rules the input out (the core checks it for its own callers). Written out here, so that the
# test does not walk the same class tree that the registry of problem types is built from.
DOMAIN_ERRORS: dict[str, tuple[str, dict[str, Any]] | None] = {
    "invalid-input": None,
    "invalid-shape": None,
    "invalid-sequence": None,
    "invalid-axes": None,
    "non-finite": ("/v1/convert", {"rotation": {"type": "rotation_vector",
                                                "vector": [1.7e308, 0, 1.7e308]}}),
    "zero-norm": ("/v1/convert", {"rotation": {"type": "axis_angle", "axis": [0, 0, 0],
                                               "angle": 1}}),
    "not-orthogonal": ("/v1/convert", {"rotation": {"type": "matrix", "matrix": [
        [1, 0.1, 0], [0, 1, 0], [0, 0, 1]]}}),
    "improper-rotation": ("/v1/convert", {"rotation": {"type": "matrix", "matrix": [
        [1, 0, 0], [0, 1, 0], [0, 0, -1]]}}),
    "singular-matrix": ("/v1/convert", {"rotation": {"type": "matrix", "matrix": [
        [1, 0, 0], [0, 1, 0], [0, 0, 0]]}}),
    "not-affine": ("/v1/transform/inverse", {"transform": {"type": "matrix", "matrix": [
        [1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}}),
    "shear": ("/v1/transform/decompose", {"matrix": [[1, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0],
                                                     [0, 0, 0, 1]]}),
    "reflection": ("/v1/transform/decompose", {"matrix": [[-1, 0, 0, 0], [0, 1, 0, 0],
                                                          [0, 0, 1, 0], [0, 0, 0, 1]]}),
    "invalid-key-times": ("/v1/keyframes", {"times": [0], "keys": [{"time": 1, "rotation": ROT},
                                                                   {"time": 0, "rotation": ROT}]}),
    "out-of-range": ("/v1/slerp", {"start": ROT, "end": ROT, "times": [2]}),
    "spline-diverged": ("/v1/keyframes", {"method": "spline", "times": [0], "keys": [
        {"time": t, "rotation": {"type": "rotation_vector", "vector": v}} for t, v in zip(
            [0.0, 1.832, 3.291, 4.702, 4.759],
            [[-0.57, 0.32, 0.53], [0.96, 0.57, -0.48], [-1.09, 2.25, 0.25], [-0.18, -0.12, -0.11],
             [-0.13, 2.25, -0.6]], strict=True)]}),
    "length-mismatch": ("/v1/align", {"source": [[1, 0, 0], [0, 1, 0]], "target": [[1, 0, 0]]}),
    "invalid-weights": ("/v1/mean", {"rotations": [ROT, ROT], "weights": [0, 0]}),
    "not-unique": ("/v1/mean", {"rotations": [ROT, {"type": "axis_angle", "axis": [0, 0, 1],
                                                      "angle": 3.141592653589793}]}),
    "invalid-davenport-axes": ("/v1/convert", {"rotation": {
        "type": "davenport", "axes": [[1, 0, 0], [1, 1, 0], [0, 0, 1]], "frame": "extrinsic",
        "angles": [0, 0, 0]}}),
    "invalid-inertia": ("/v1/rigid-body", {"inertia": [[1, 0.5, 0], [0, 2, 0], [0, 0, 3]],
                                           "omega": [0, 0, 1], "dt": 0.1, "steps": 1}),
}  # fmt: skip


def test_every_domain_error_is_a_documented_problem_type(client: TestClient) -> None:
    from service.core import errors as core_errors

    codes = {c.code for c in vars(core_errors).values()
             if isinstance(c, type) and issubclass(c, core_errors.RotationError)}  # fmt: skip
    assert codes == set(DOMAIN_ERRORS), "a new domain error needs a row here"
    for code, case in DOMAIN_ERRORS.items():
        documented = client.get(f"/problems/{code}")
        assert documented.status_code == 200, code
        assert documented.json()["status"] == 422
        if case is not None:
            problem(client.post(case[0], json=case[1]), 422, code)


def test_loc_is_a_path_into_the_body_even_with_confusing_keys(client: TestClient) -> None:
    body = problem(client.post("/v1/convert", json={"single": 1, "rotation": {"type": "cardan",
                   "angles": [0, 0, 0]}}), 422, "validation-error")  # fmt: skip
    assert body["errors"][0]["loc"] == ["body", "single"]
    body = problem(client.post("/v1/convert", json={"rotation": {"type": "cardan", "angles": [
        0, 0, "x"]}, "batch": {}}), 422, "validation-error")  # fmt: skip
    assert {tuple(e["loc"]) for e in body["errors"]} == {("body", "rotation", "angles", 2),
                                                         ("body", "batch")}  # fmt: skip
    body = problem(client.post("/v1/convert", json=[]), 422, "validation-error")
    assert body["errors"][0]["loc"] == ["body"]


def test_first_bad_rotation_in_request_order_is_reported(client: TestClient) -> None:
    rotations = [
        {"type": "quaternion", "w": 1, "x": 0, "y": 0, "z": 0},
        {"type": "axis_angle", "axis": [0, 0, 0], "angle": 1},
        {"type": "quaternion", "w": 0, "x": 0, "y": 0, "z": 0},
    ]
    body = problem(client.post("/v1/convert", json={"rotations": rotations}), 422, "zero-norm")
    assert body["errors"][0]["loc"] == ["body", "rotations", 1, "axis"]


def test_overflowing_rotation_vector_is_a_located_domain_error(client: TestClient) -> None:
    r = client.post(
        "/v1/convert",
        json={"rotation": {"type": "rotation_vector", "vector": [1.7e308, 0, 1.7e308]}},
    )
    body = problem(r, 422, "non-finite")
    assert body["errors"][0]["loc"] == ["body", "rotation", "vector"]
    r = client.post(
        "/v1/convert", json={"rotation": {"type": "rotation_vector", "vector": [1e200, 0, 0]}}
    )
    assert r.status_code == 200  # huge but finite: a valid (if meaningless) rotation


def test_head_healthz(client: TestClient) -> None:
    r = client.head("/healthz")
    assert r.status_code == 200
    assert r.content == b""


def test_a_huge_unknown_key_is_not_echoed_whole(client: TestClient) -> None:
    key = "k" * 2_000_000
    r = client.post("/v1/convert", json={"rotation": {"type": "cardan", "angles": [0, 0, 0]},
                                         key: 1})  # fmt: skip
    body = problem(r, 422, "validation-error")
    assert len(r.content) < 2_000
    assert body["errors"][0]["loc"][1].startswith("k" * 64 + "… (2000000 characters)")
