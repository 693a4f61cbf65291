"""Large batches are computed in cache-sized blocks (_arrays.blockwise): the results must be the
same, bit for bit, as computing the items in small batches, including broadcasting, tuple
results and batches of several axes."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from service.core import axis_angle, euler, interpolation, matrix, quaternion
from service.core._arrays import BLOCK

from ..helpers import random_quaternions

N = 3 * BLOCK + 17  # more than one block, and a partial last one
Q = random_quaternions(N, seed=21)
P = random_quaternions(N, seed=22)
POINTS = np.random.default_rng(23).normal(size=(N, 3))
ANGLES = np.random.default_rng(24).uniform(-np.pi, np.pi, (N, 3))
U = np.linspace(-0.5, 1.5, N)
Q0, Q1 = Q[5], Q[6]


def pieces(f: Callable[[slice], Any]) -> Any:
    """f on consecutive small slices of the batch, concatenated."""
    parts = [f(slice(s, s + 1000)) for s in range(0, N, 1000)]
    if isinstance(parts[0], tuple):
        return tuple(np.concatenate(p) for p in zip(*parts, strict=True))
    return np.concatenate(parts)


CASES: dict[str, tuple[Callable[[], Any], Callable[[slice], Any]]] = {
    "multiply": (lambda: quaternion.multiply(P, Q), lambda s: quaternion.multiply(P[s], Q[s])),
    "multiply (broadcast)": (lambda: quaternion.multiply(Q0, Q),
                             lambda s: quaternion.multiply(Q0, Q[s])),
    "canonical": (lambda: quaternion.canonical(-Q), lambda s: quaternion.canonical(-Q[s])),
    "apply (batch)": (lambda: quaternion.apply(Q, POINTS),
                      lambda s: quaternion.apply(Q[s], POINTS[s])),
    "matrix (row)": (lambda: matrix.from_quaternion(Q, vectors="row"),
                     lambda s: matrix.from_quaternion(Q[s], vectors="row")),
    "matrix -> quaternion": (
        lambda: matrix.to_quaternion(matrix.from_quaternion(Q, vectors="column"), vectors="column"),
        lambda s: matrix.to_quaternion(matrix.from_quaternion(Q[s], vectors="column"),
                                       vectors="column"),
    ),
    "euler -> quaternion": (lambda: euler.to_quaternion(ANGLES, "zxz", "intrinsic"),
                            lambda s: euler.to_quaternion(ANGLES[s], "zxz", "intrinsic")),
    "quaternion -> euler": (lambda: euler.from_quaternion(Q, "yxz", "extrinsic"),
                            lambda s: euler.from_quaternion(Q[s], "yxz", "extrinsic")),
    "axis-angle": (lambda: axis_angle.from_quaternion(Q),
                   lambda s: axis_angle.from_quaternion(Q[s])),
    "rotation vector": (lambda: axis_angle.quaternion_to_rotvec(Q),
                        lambda s: axis_angle.quaternion_to_rotvec(Q[s])),
    "rotation vector -> quaternion": (
        lambda: axis_angle.rotvec_to_quaternion(ANGLES),
        lambda s: axis_angle.rotvec_to_quaternion(ANGLES[s]),
    ),
    "slerp": (lambda: interpolation.slerp(Q0, Q1, U),
              lambda s: interpolation.slerp(Q0, Q1, U[s])),
}  # fmt: skip


def as_tuple(x: Any) -> tuple[Any, ...]:
    return x if isinstance(x, tuple) else (x,)


@pytest.mark.parametrize("name", list(CASES))
def test_blocked_equals_small_batches(name: str) -> None:
    whole, by_pieces = CASES[name]
    got, expected = whole(), pieces(by_pieces)
    for g, e in zip(as_tuple(got), as_tuple(expected), strict=True):
        assert g.shape == e.shape
        np.testing.assert_array_equal(g, e)


def test_large_inputs_with_an_empty_batch() -> None:
    """Found by schema fuzzing: 9,825 rotations applied to 0 points gave an IndexError."""
    q = np.broadcast_to(Q[0], (N, 1, 4))
    assert quaternion.apply(q, np.zeros((1, 0, 3))).shape == (N, 0, 3)
    assert matrix.from_quaternion(np.zeros((0, 4)), vectors="row").shape == (0, 3, 3)


def test_batches_of_several_axes_keep_their_shape() -> None:
    q = Q[: 2 * (N // 2)].reshape(2, N // 2, 4)
    R = matrix.from_quaternion(q, vectors="column")
    assert R.shape == (2, N // 2, 3, 3)
    np.testing.assert_array_equal(R[1, 7], matrix.from_quaternion(q[1, 7], vectors="column"))
    angles, locked = euler.from_quaternion(q, "xyz", "extrinsic")
    assert angles.shape == (2, N // 2, 3) and locked.shape == (2, N // 2)
