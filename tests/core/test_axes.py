"""Coordinate systems (service.core.axes): the 48 axis systems and changes of basis between them.

The expected values are written out independently of the code: a table of engine-to-engine
changes of axes derived by hand from the letters, and the defining property of a change of
basis P: the re-expressed rotation moves re-expressed points to the re-expressed images,
R' (P v) = P (R v), which a wrong sign rule for quaternions or axial vectors breaks.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from service.core import axes, axis_angle, matrix, quaternion
from service.core.errors import InvalidAxesError

from ..helpers import mirror_points, mirror_quaternion, rotation_distance
from ..strategies import points, quaternions

ALL_AXES = [
    "".join(letters)
    for pairs in itertools.permutations(["RL", "UD", "FB"])
    for letters in itertools.product(*pairs)
]


def test_there_are_48_systems_and_half_are_right_handed() -> None:
    assert len(set(ALL_AXES)) == 48
    hands = [axes.handedness(a) for a in ALL_AXES]
    assert hands.count("right") == hands.count("left") == 24
    named = {"RUB": "right", "RUF": "left", "RFU": "right", "FRU": "left", "FLU": "right",
             "RDF": "right", "FRD": "right"}  # fmt: skip
    assert {a: axes.handedness(a) for a in named} == named


@pytest.mark.parametrize(
    ("source", "target", "point", "q_image"),
    [  # (x, y, z) -> point; (w, x, y, z) -> q_image, by hand from the letters
        ("RUF", "RFU", (1, 3, 2), (1, -1, -3, -2)),  # Unity -> Blender
        ("RUB", "RUF", (1, 2, -3), (1, -1, -2, 3)),  # three.js -> Babylon
        ("RFU", "RUB", (1, 3, -2), (1, 1, 3, -2)),  # Blender -> three.js
        ("FRU", "RUF", (2, 3, 1), (1, 2, 3, 1)),  # Unreal -> Unity
        ("FRU", "RFU", (2, 1, 3), (1, -2, -1, -3)),  # Unreal -> Blender
        ("FLU", "RUB", (-2, 3, -1), (1, -2, 3, -1)),  # ROS -> three.js
        ("FRD", "FLU", (1, -2, -3), (1, 1, -2, -3)),  # NED body -> ROS
        ("RUB", "RUB", (1, 2, 3), (1, 1, 2, 3)),  # glTF -> three.js: the same coordinates
    ],
)
def test_changes_of_basis_match_the_table(
    source: str, target: str, point: tuple[int, ...], q_image: tuple[int, ...]
) -> None:
    change = axes.ChangeOfBasis.between(source, target)
    np.testing.assert_array_equal(change.points(np.array([1.0, 2.0, 3.0])), point)
    np.testing.assert_array_equal(change.quaternion(np.array([1.0, 1.0, 2.0, 3.0])), q_image)
    assert change.det == (1 if axes.handedness(source) == axes.handedness(target) else -1)


def test_handedness_systems_differ_by_the_z_mirror() -> None:
    change = axes.ChangeOfBasis.between(axes.HANDEDNESS_AXES["left"], axes.HANDEDNESS_AXES["right"])
    p = np.array([[1.0, -2.0, 3.0]])
    q = quaternion.normalize([0.3, -0.1, 0.5, 0.8])
    np.testing.assert_array_equal(change.points(p), mirror_points(p))
    np.testing.assert_array_equal(change.quaternion(q), mirror_quaternion(q))


@given(st.sampled_from(ALL_AXES), st.sampled_from(ALL_AXES), quaternions(), points())
def test_a_change_of_basis_carries_rotations_with_the_points(
    source: str, target: str, q: np.ndarray, p: np.ndarray
) -> None:
    change = axes.ChangeOfBasis.between(source, target)
    moved = change.quaternion(q)
    scale = 1 + np.abs(p).max()
    np.testing.assert_allclose(
        quaternion.apply(moved, change.points(p)), change.points(quaternion.apply(q, p)),
        atol=1e-12 * scale,
    )  # fmt: skip
    for vectors in ("row", "column"):
        assert vectors == "row" or vectors == "column"
        R = matrix.from_quaternion(q, vectors=vectors)
        np.testing.assert_allclose(
            change.matrix(R), matrix.from_quaternion(moved, vectors=vectors), atol=1e-12
        )
    # a rotation vector re-expressed as an axial vector is the re-expressed rotation's
    rotvec = axis_angle.quaternion_to_rotvec(q)
    back = axis_angle.rotvec_to_quaternion(change.axial(rotvec))
    assert rotation_distance(back, moved) < 1e-12
    # and there and back is the identity
    reverse = axes.ChangeOfBasis.between(target, source)
    np.testing.assert_allclose(reverse.points(change.points(p)), p, atol=0)


def test_transforms_move_their_translation_as_a_point() -> None:
    change = axes.ChangeOfBasis.between("RUF", "FLU")
    C = np.eye(4)
    C[:3, 3] = [1.0, 2.0, 3.0]
    moved = change.transform(C)
    np.testing.assert_array_equal(moved[:3, 3], change.points(np.array([1.0, 2.0, 3.0])))
    np.testing.assert_array_equal(moved[3], [0, 0, 0, 1])


@pytest.mark.parametrize(
    ("given", "message"),
    [
        ("RUU", "uses the pair U/D twice ('U' and 'U')"),
        ("RLF", "uses the pair R/L twice ('R' and 'L')"),
        ("XYZ", "three letters from R/L"),
        ("RU", "three letters from R/L"),
        ("ruf", "three letters from R/L"),
    ],
)
def test_invalid_axes_say_what_is_wrong(given: str, message: str) -> None:
    with pytest.raises(InvalidAxesError, match=message.replace("(", r"\(").replace(")", r"\)")):
        axes.frame(given)


def test_systems_lists_the_48() -> None:
    assert sorted(axes.SYSTEMS) == sorted(ALL_AXES)


DIAGONALS = st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3)


@given(st.sampled_from(ALL_AXES), st.sampled_from(ALL_AXES), DIAGONALS)
def test_a_diagonal_tensor_stays_diagonal_and_permuted(
    source: str, target: str, values: list[float]
) -> None:
    """Scale factors and principal moments: P diag(d) Pᵀ is diag(diagonal(d)), no sign change."""
    change = axes.ChangeOfBasis.between(source, target)
    d = np.array(values)
    moved = change.matrix(np.diag(d))
    np.testing.assert_array_equal(moved, np.diag(change.diagonal(d)))
    np.testing.assert_array_equal(np.sort(change.diagonal(d)), np.sort(d))
