"""service.api.conventions, seen through the API: how values leave (no -0.0, finite)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient

from service.core import matrix, motion, quaternion, transform

SQRT_HALF = float(np.sqrt(0.5))
Y_HALF = {"type": "quaternion", "w": SQRT_HALF, "x": 0, "y": -SQRT_HALF, "z": 0}


def has_negative_zero(a: Any) -> bool:
    a = np.asarray(a, dtype=float)
    return bool(np.any((a == 0) & np.signbit(a)))


# (path, body, what the core computes for it before the clean-up): each case is one where the
# raw result really holds -0.0, so that the test fails if the clean-up is left out.
CASES: list[tuple[str, dict[str, Any], Callable[[], Any]]] = [
    ("/v1/convert", {"rotation": Y_HALF, "to": ["matrix"]},
     lambda: matrix.from_quaternion(np.array([SQRT_HALF, 0, -SQRT_HALF, 0]), vectors="row")),
    ("/v1/convert", {"rotations": [Y_HALF, Y_HALF], "to": ["matrix"]},
     lambda: matrix.from_quaternion(np.array([[SQRT_HALF, 0, -SQRT_HALF, 0]] * 2), vectors="row")),
    ("/v1/motion", {"speed": -0.0, "position": [-0.0, 0, 0], "steps": 1, "to": ["quaternion"],
                    "turn": {"type": "cardan", "angles": [0, 0, 0]}},
     lambda: motion.drive([-0.0, 0, 0], quaternion.identity(), [0, 0, -1], -0.0, [0, 0, 0], 1,
                          "world")[0]),
    ("/v1/transform", {"rotation": {"type": "cardan", "angles": [0, 0, 0]},
                       "translation": [-0.0, 0, -0.0]},
     lambda: transform.from_parts([1, 1, 1], quaternion.identity(), [-0.0, 0, -0.0],
                                  vectors="row")),
    ("/v1/transform/decompose", {"matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0],
                                            [-0.0, 0, 0, 1]], "to": ["quaternion"]},
     lambda: transform.to_parts(np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0],
                                          [-0.0, 0, 0, 1.0]]), vectors="row")[2]),
]  # fmt: skip


@pytest.mark.parametrize(("path", "body", "raw"), CASES, ids=[c[0] for c in CASES])
def test_no_negative_zero_leaves(
    client: TestClient, path: str, body: dict[str, Any], raw: Callable[[], Any]
) -> None:
    assert has_negative_zero(raw()), "precondition: the core's result holds -0.0"
    r = client.post(path, json=body)
    assert r.status_code == 200, r.text
    assert "-0.0" not in r.text


def test_results_beyond_float64_are_refused_not_nulled(client: TestClient) -> None:
    """orjson would write an infinity as null; the conventions object refuses it first."""
    body = {"rotation": {"type": "rotation_vector", "vector": [0, 0, 0.7]},
            "points": [[1.7e308, 1.7e308, 0]]}  # fmt: skip
    r = client.post("/v1/rotate", json=body)
    assert r.status_code == 422 and r.json()["type"] == "/problems/non-finite-result"
    r = client.post("/v1/integrate", json={"omega": [0, 0, 1e-300], "dt": 1e308, "steps": 2})
    assert r.status_code == 422 and r.json()["type"] == "/problems/non-finite-result"
