"""Coordinate systems: what +x, +y and +z point to, and re-expressing values in another system.

An axis system is three letters, one per axis x, y, z, from R/L (right/left), U/D (up/down) and
F/B (forward/back), each pair used exactly once: 48 systems. The letters name directions as a
viewer of the scene sees them, F being the way the default camera looks, so a scene moved between
two systems keeps its shape and place. Handedness follows from the letters: R x U = B is
right-handed, so "RUB" (OpenGL) is right-handed and "RUF" (the DX Library, DirectX, Unity) is
left-handed; the two differ by the z mirror (x, y, z) -> (x, y, -z).

A point with coordinates v in system S sits at A_S v, where the columns of A_S are the physical
directions of S's axes (in the right-handed frame right, up, back). In system T the same point
has coordinates v' = P v with P = A_Tᵀ A_S, a signed permutation. Everything else follows:

- points, positions, translations and directions: v' = P v;
- a rotation (either vector convention) R' = P R Pᵀ; a 4x4 transform diag(P, 1) M diag(Pᵀ, 1);
- axial vectors (rotation vectors, angular velocity, angular momentum) pick up det P, since a
  mirror reverses the sense of turning: ω' = det(P) P ω; a unit quaternion (w; u) becomes
  (w; det(P) P u), its vector part being axial;
- a second-order tensor (inertia) I' = P I Pᵀ;
- the diagonal of a diagonal tensor (scale factors along the axes, principal moments) is
  permuted, without signs: P diag(s) Pᵀ = diag(|P| s).

Euler angles are recomputed from the re-expressed rotation rather than mapped angle by angle.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ._arrays import Array
from .errors import InvalidAxesError

Handedness = Literal["left", "right"]

#: letter -> (physical axis, sign) in the right-handed frame (right, up, back)
_DIRECTIONS = {"R": (0, 1.0), "L": (0, -1.0), "U": (1, 1.0), "D": (1, -1.0),
               "B": (2, 1.0), "F": (2, -1.0)}  # fmt: skip
_PAIRS = ("R/L", "U/D", "F/B")

#: The axis system that each handedness stands for.
HANDEDNESS_AXES: dict[Handedness, str] = {"left": "RUF", "right": "RUB"}

#: All 48 axis systems: a letter of each pair for x, y and z, in every order of the pairs.
SYSTEMS: tuple[str, ...] = tuple(
    x + y + z
    for pairs in itertools.permutations(("RL", "UD", "FB"))
    for x, y, z in itertools.product(*pairs)
)


def frame(axes: str, name: str = "axes") -> Array:
    """The 3x3 matrix whose columns are the physical directions of the axes of ``axes``.

    Raises
    ------
    InvalidAxesError
        Not three letters from R, L, U, D, F, B with each pair R/L, U/D, F/B used once.
    """
    if len(axes) != 3 or any(letter not in _DIRECTIONS for letter in axes):
        raise InvalidAxesError(
            f"{name} must be three letters from R/L (right/left), U/D (up/down) and F/B "
            f"(forward/back), one per axis x, y, z, e.g. 'RUF' or 'FLU'; got {axes!r}",
            field=name,
        )
    A = np.zeros((3, 3))
    used: dict[int, str] = {}
    for column, letter in enumerate(axes):
        physical, sign = _DIRECTIONS[letter]
        if physical in used:
            raise InvalidAxesError(
                f"{name} {axes!r} uses the pair {_PAIRS[physical]} twice ({used[physical]!r} "
                f"and {letter!r}); each of R/L, U/D and F/B must name exactly one axis",
                field=name,
            )
        used[physical] = letter
        A[physical, column] = sign
    return A


def handedness(axes: str, name: str = "axes") -> Handedness:
    """'right' when x cross y = z in ``axes``, else 'left' (:class:`InvalidAxesError` naming
    the field ``name`` for an invalid system)."""
    return "right" if np.linalg.det(frame(axes, name)) > 0 else "left"


@dataclass(frozen=True)
class ChangeOfBasis:
    """Re-express values given in ``source`` axes in ``target`` axes (see the module doc)."""

    source: str
    target: str
    P: Array  #: (3, 3) signed permutation, v_target = P v_source
    det: float  #: +1 for a proper change (same handedness), -1 for a mirror

    @classmethod
    def between(cls, source: str, target: str) -> ChangeOfBasis:
        P = frame(target, "output_axes").T @ frame(source)
        return cls(source, target, P, float(round(np.linalg.det(P))))

    @property
    def identity(self) -> bool:
        return self.source == self.target

    def points(self, v: Array) -> Array:
        """Points, positions, translations and directions, shape (..., 3)."""
        result: Array = v @ self.P.T
        return result

    def axial(self, v: Array) -> Array:
        """Rotation vectors, angular velocities and momenta, shape (..., 3)."""
        result: Array = self.det * (v @ self.P.T)
        return result

    def diagonal(self, d: Array) -> Array:
        """The diagonal (..., 3) of a diagonal tensor, such as scale factors along the axes or
        principal moments: P diag(d) Pᵀ = diag(|P| d), permuted and never negated."""
        result: Array = d @ np.abs(self.P).T
        return result

    def quaternion(self, q: Array) -> Array:
        """Unit quaternions (w, x, y, z), shape (..., 4)."""
        out = np.empty(np.shape(q))
        out[..., 0] = q[..., 0]
        out[..., 1:] = self.axial(q[..., 1:])
        return out

    def matrix(self, R: Array) -> Array:
        """3x3 rotation matrices or tensors (inertia), in either vector convention."""
        result: Array = self.P @ R @ self.P.T
        return result

    def transform(self, M: Array) -> Array:
        """4x4 affine transforms, in either vector convention."""
        P4 = np.eye(4)
        P4[:3, :3] = self.P
        result: Array = P4 @ M @ P4.T
        return result
