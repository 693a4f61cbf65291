"""Every method of the client, sync and async, against a live server: the answer is the JSON
answer of the same request sent by hand (so the method posts to the right path with the right
fields), with points and frames as float64 arrays."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from rotation_client import (
    Client,
    axis_angle,
    cardan,
    euler,
    key,
    matrix,
    quaternion,
    quaternions,
    rotation_vector,
    segment,
    srt,
    step,
    transform_matrix,
)

from ..servers import Server
from .conftest import require
from .support import both, raw, same

DEG = {"unit": "deg"}
CARDAN = {"type": "cardan", "angles": [10.0, 20.0, 30.0]}
Z90 = {"type": "axis_angle", "axis": [0.0, 0.0, 1.0], "angle": 90.0}

# (method, keyword arguments, path, the JSON body they stand for (None: a GET), needs a path)
CASES: list[tuple[str, dict[str, Any], str, dict[str, Any] | None, str | None]] = [
    ("convert", {"rotation": cardan(10, 20, 30), "unit": "deg", "to": "quaternion"},
     "/v1/convert", {"rotation": CARDAN, "unit": "deg", "to": ["quaternion"]}, None),
    ("convert",
     {"rotations": [quaternion(1, 0, 0, 1), euler("zyx", [10, 20, 30], frame="intrinsic"),
                    rotation_vector([0, 0.5, 0]), matrix(np.eye(3))],
      "euler": {"sequence": "zyx", "frame": "intrinsic"}, "to": ["euler", "matrix"],
      "preset": "scipy"},
     "/v1/convert",
     {"rotations": [{"type": "quaternion", "w": 1.0, "x": 0.0, "y": 0.0, "z": 1.0},
                    {"type": "euler", "angles": [10.0, 20.0, 30.0], "sequence": "zyx",
                     "frame": "intrinsic"},
                    {"type": "rotation_vector", "vector": [0.0, 0.5, 0.0]},
                    {"type": "matrix", "matrix": np.eye(3).tolist()}],
      "euler": {"sequence": "zyx", "frame": "intrinsic"}, "to": ["euler", "matrix"],
      "preset": "scipy"}, None),
    ("convert", {"rotations": quaternions([[0, 0, 1, 1], [0, 0, 0, 1]], order="xyzw"),
                 "to": "quaternion"},
     "/v1/convert", {"rotations": [{"type": "quaternion", "w": 1, "x": 0, "y": 0, "z": 1},
                                   {"type": "quaternion", "w": 1, "x": 0, "y": 0, "z": 0}],
                     "to": ["quaternion"]}, None),
    ("rotate", {"rotation": axis_angle([0, 0, 1], 90), "points": [[1, 0, 0], [0, 0, 1]], **DEG},
     "/v1/rotate", {"rotation": Z90, "points": [[1, 0, 0], [0, 0, 1]], **DEG}, None),
    ("rotate", {"rotation": cardan(0, 0, 1), "points": np.empty((0, 3))},
     "/v1/rotate", {"rotation": {"type": "cardan", "angles": [0, 0, 1]}, "points": []}, None),
    ("compose", {"rotations": [axis_angle([1, 0, 0], 0.1), axis_angle([0, 1, 0], 0.2)],
                 "frame": "body", "to": ["cardan"]},
     "/v1/compose", {"rotations": [{"type": "axis_angle", "axis": [1, 0, 0], "angle": 0.1},
                                   {"type": "axis_angle", "axis": [0, 1, 0], "angle": 0.2}],
                     "frame": "body", "to": ["cardan"]}, None),
    ("relative", {"start": cardan(0, 0, 10), "end": cardan(0, 0, 40), "to": "axis_angle", **DEG},
     "/v1/relative", {"start": {"type": "cardan", "angles": [0, 0, 10]},
                      "end": {"type": "cardan", "angles": [0, 0, 40]}, "to": ["axis_angle"],
                      **DEG}, None),
    ("transform", {"scale": [2, 2, 2], "rotation": axis_angle([0, 0, 1], 90),
                   "translation": np.array([10, 0, 0]), "preset": "opengl", **DEG},
     "/v1/transform", {"scale": [2, 2, 2], "rotation": Z90, "translation": [10, 0, 0],
                       "preset": "opengl", **DEG}, None),
    ("decompose", {"matrix": [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 5, 1]],
                   "reflection": "negate_x", "to": "quaternion"},
     "/v1/transform/decompose",
     {"matrix": [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 5, 1]],
      "reflection": "negate_x", "to": ["quaternion"]}, None),
    ("apply", {"transform": srt(axis_angle([0, 0, 1], 90), scale=[2, 2, 2],
                                translation=[10, 0, 0]), "points": [[1, 0, 0], [0, 0, 1]], **DEG},
     "/v1/transform/apply",
     {"transform": {"type": "srt", "rotation": Z90, "scale": [2, 2, 2],
                    "translation": [10, 0, 0]}, "points": [[1, 0, 0], [0, 0, 1]], **DEG}, None),
    ("transform_compose", {"transforms": [srt(cardan(0, 0, 1), translation=[1, 0, 0]),
                                          transform_matrix(np.diag([2.0, 2, 2, 1]))]},
     "/v1/transform/compose",
     {"transforms": [{"type": "srt", "rotation": {"type": "cardan", "angles": [0, 0, 1]},
                      "translation": [1, 0, 0]},
                     {"type": "matrix", "matrix": np.diag([2.0, 2, 2, 1]).tolist()}]}, None),
    ("transform_inverse", {"transform": srt(cardan(0, 0, 1), scale=[1, 2, 4],
                                            translation=[1, 2, 3])},
     "/v1/transform/inverse",
     {"transform": {"type": "srt", "rotation": {"type": "cardan", "angles": [0, 0, 1]},
                    "scale": [1, 2, 4], "translation": [1, 2, 3]}}, None),
    ("slerp", {"start": cardan(0, 0, 0), "end": cardan(0, 0, 90), "frames": 3, "to": "quaternion",
               "points": [[1, 0, 0]], **DEG},
     "/v1/slerp", {"start": {"type": "cardan", "angles": [0, 0, 0]},
                   "end": {"type": "cardan", "angles": [0, 0, 90]}, "frames": 3,
                   "to": ["quaternion"], "points": [[1, 0, 0]], **DEG}, None),
    ("slerp", {"start": cardan(0, 0, 0), "end": cardan(0, 0, 90), "times": np.array([0, 0.3]),
               "method": "nlerp", "path": "direct", "to": ["matrix"], **DEG},
     "/v1/slerp", {"start": {"type": "cardan", "angles": [0, 0, 0]},
                   "end": {"type": "cardan", "angles": [0, 0, 90]}, "times": [0, 0.3],
                   "method": "nlerp", "path": "direct", "to": ["matrix"], **DEG}, None),
    ("keyframes", {"keys": [key(0, cardan(0, 0, 0)), key(1, cardan(0, 0, 90)),
                            key(2, cardan(0, 90, 90))],
                   "times": [0, 0.5, 1.5], "method": "spline", "to": "quaternion",
                   "angular_velocity_frame": "body", **DEG},
     "/v1/keyframes",
     {"keys": [{"time": 0, "rotation": {"type": "cardan", "angles": [0, 0, 0]}},
               {"time": 1, "rotation": {"type": "cardan", "angles": [0, 0, 90]}},
               {"time": 2, "rotation": {"type": "cardan", "angles": [0, 90, 90]}}],
      "times": [0, 0.5, 1.5], "method": "spline", "to": ["quaternion"],
      "angular_velocity_frame": "body", **DEG}, None),
    ("trajectory", {"points": np.array([[1.0, 0, 0], [0, 1, 0]]),
                    "steps": [step(cardan(0, 0, 0.1), 3), step(cardan(0.2, 0, 0), 2, frame="body")],
                    "to": ["quaternion"], "method": "matrix"},
     "/v1/trajectory",
     {"points": [[1, 0, 0], [0, 1, 0]],
      "steps": [{"rotation": {"type": "cardan", "angles": [0, 0, 0.1]}, "repeat": 3},
                {"rotation": {"type": "cardan", "angles": [0.2, 0, 0]}, "repeat": 2,
                 "frame": "body"}], "to": ["quaternion"], "method": "matrix"}, None),
    ("motion", {"speed": 1.5, "turn": cardan(0, 10, 0), "steps": 3, "forward": [0, 0, 1],
                "to": "quaternion", **DEG},
     "/v1/motion", {"speed": 1.5, "turn": {"type": "cardan", "angles": [0, 10, 0]}, "steps": 3,
                    "forward": [0, 0, 1], "to": ["quaternion"], **DEG}, None),
    ("integrate", {"dt": 0.1, "omega": [0, 0, 1], "steps": 4, "every": 2, "to": "quaternion"},
     "/v1/integrate", {"dt": 0.1, "omega": [0, 0, 1], "steps": 4, "every": 2,
                       "to": ["quaternion"]}, None),
    ("integrate", {"dt": 0.5, "segments": [segment([0, 0, 1], 2), segment([1, 0, 0], 1)],
                   "rotation": cardan(0, 0, 1), "frame": "body", "to": "axis_angle"},
     "/v1/integrate", {"dt": 0.5, "segments": [{"omega": [0, 0, 1], "steps": 2},
                                               {"omega": [1, 0, 0], "steps": 1}],
                       "rotation": {"type": "cardan", "angles": [0, 0, 1]}, "frame": "body",
                       "to": ["axis_angle"]}, None),
    ("rigid_body", {"inertia": [1, 2, 3], "omega": [0.1, 1, 0.1], "dt": 0.01, "steps": 10,
                    "every": 5, "omega_frame": "world", "to": "quaternion"},
     "/v1/rigid-body", {"inertia": [1, 2, 3], "omega": [0.1, 1, 0.1], "dt": 0.01, "steps": 10,
                        "every": 5, "omega_frame": "world", "to": ["quaternion"]}, None),
    ("health", {}, "/healthz", None, None),
    # API v1 part 2, from other branches
    ("inverse", {"rotation": cardan(0.1, 0.2, 0.3), "to": "quaternion"},
     "/v1/inverse", {"rotation": {"type": "cardan", "angles": [0.1, 0.2, 0.3]},
                     "to": ["quaternion"]}, "/v1/inverse"),
    ("inverse", {"rotations": [cardan(0.1, 0.2, 0.3), quaternion(0, 1, 0, 0)]},
     "/v1/inverse", {"rotations": [{"type": "cardan", "angles": [0.1, 0.2, 0.3]},
                                   {"type": "quaternion", "w": 0, "x": 1, "y": 0, "z": 0}]},
     "/v1/inverse"),
    ("align", {"source": np.array([[1.0, 0, 0], [0, 1, 0]]), "target": [[0, 1, 0], [-1, 0, 0]],
               "weights": [1, 2], "to": "quaternion"},
     "/v1/align", {"source": [[1, 0, 0], [0, 1, 0]], "target": [[0, 1, 0], [-1, 0, 0]],
                   "weights": [1, 2], "to": ["quaternion"]}, "/v1/align"),
    ("mean", {"rotations": [cardan(0, 0, 0.1), cardan(0, 0, 0.3)], "weights": [1, 3]},
     "/v1/mean", {"rotations": [{"type": "cardan", "angles": [0, 0, 0.1]},
                                {"type": "cardan", "angles": [0, 0, 0.3]}], "weights": [1, 3]},
     "/v1/mean"),
    ("random", {"count": 3, "seed": 7, "to": "quaternion"},
     "/v1/random", {"count": 3, "seed": 7, "to": ["quaternion"]}, "/v1/random"),
    ("presets", {}, "/v1/presets", None, "/v1/presets"),
    ("convert", {"rotation": cardan(10, 20, 30), "preset": "unity", "to": "quaternion"},
     "/v1/convert", {"rotation": CARDAN, "preset": "unity", "to": ["quaternion"]},
     "/v1/presets"),
]  # fmt: skip


@pytest.mark.parametrize(
    ("method", "kwargs", "path", "body", "needs"),
    CASES,
    ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)],
)
def test_method_sync_and_async_answer_as_json(
    server: Server,
    openapi: dict[str, Any],
    method: str,
    kwargs: dict[str, Any],
    path: str,
    body: dict[str, Any] | None,
    needs: str | None,
) -> None:
    if needs:
        require(openapi, needs)
    expected = raw(server.base, path, body)
    sync, asynchronous = both(server.base, lambda c: getattr(c, method)(**kwargs))
    same(sync, expected)
    same(asynchronous, expected)


def test_every_operation_has_a_method(openapi: dict[str, Any]) -> None:
    """Each POST operation of the server and each part 2 name has its method, named after the
    path (``/v1/rigid-body`` -> ``rigid_body``, ``/v1/transform/apply`` -> ``apply``)."""
    named = {"/v1/transform/decompose": "decompose", "/v1/transform/apply": "apply",
             "/v1/transform/compose": "transform_compose",
             "/v1/transform/inverse": "transform_inverse"}  # fmt: skip
    posts = [p for p, ops in openapi["paths"].items() if p.startswith("/v1/") and "post" in ops]
    assert len(posts) >= 15
    for path in posts:
        name = named.get(path, path.removeprefix("/v1/").replace("-", "_"))
        assert callable(getattr(Client, name, None)), path
    tested = {c[0] for c in CASES}
    for name in ("inverse", "align", "mean", "random", "presets"):  # API v1 part 2
        assert name in tested and callable(getattr(Client, name))


@pytest.mark.parametrize("path", ["convert", "/v1/convert"])
def test_call_any_path(server: Server, path: str) -> None:
    body = {"rotation": CARDAN, "unit": "deg", "to": ["matrix"]}
    expected = raw(server.base, "/v1/convert", body)
    sync, asynchronous = both(server.base, lambda c: c.call(path, body))
    same(sync, expected)
    same(asynchronous, expected)
    text, _ = both(server.base, lambda c: c.call(path, b'{"rotation": {"type": "cardan", '
                                                    b'"angles": [10, 20, 30]}, "unit": "deg", '
                                                    b'"to": ["matrix"]}'))  # fmt: skip
    same(text, expected)
    health, _ = both(server.base, lambda c: c.call("/healthz", method="get"))
    assert health == {"status": "ok"}


def test_base_url_with_a_path_prefix_keeps_it(server: Server) -> None:
    """A base URL behind a proxy prefix (here: one that does not exist) is joined, not
    replaced: the request goes to <prefix>/v1/..., which this server answers with 404."""
    from rotation_client import ProblemError

    with Client(f"{server.base}/rotation") as client, pytest.raises(ProblemError) as caught:
        client.health()
    assert caught.value.status == 404
    assert caught.value.instance == "/rotation/healthz"
