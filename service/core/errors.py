"""Domain errors of the rotation core.

They subclass :class:`ValueError` and carry no HTTP detail. Each class has a stable ``code``
(the web layer turns it into a problem type), ``field`` names the offending input (the parameter
name of the core function, which the API keeps equal to its JSON field name) and ``index`` is the
batch position of the first offending item (an empty tuple for unbatched input).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from numpy.typing import NDArray


class RotationError(ValueError):
    """The input does not describe a valid rotation or operation."""

    code: ClassVar[str] = "invalid-input"
    title: ClassVar[str] = "Invalid input"

    def __init__(
        self, message: str, *, field: str | None = None, index: tuple[int, ...] = ()
    ) -> None:
        super().__init__(message)
        self.message = message
        self.field = field
        self.index = index

    def __str__(self) -> str:
        return self.message + where(self.index)


class ShapeError(RotationError):
    """An array does not have the shape the operation needs (e.g. 3 components)."""

    code = "invalid-shape"
    title = "Array has the wrong shape"


class NonFiniteError(RotationError):
    """An input is NaN or infinite, or a length computed from it overflows float64."""

    code = "non-finite"
    title = "Non-finite number"


class ZeroNormError(RotationError):
    """A quaternion or axis has zero length (every component zero or subnormal), so it has no
    direction."""

    code = "zero-norm"
    title = "Zero-length quaternion or axis"


class NotOrthogonalError(RotationError):
    """A rotation matrix is further from orthonormal than the tolerance; ask for the nearest
    rotation with "orthonormalize": true."""

    code = "not-orthogonal"
    title = "Matrix is not orthonormal"


class ImproperRotationError(RotationError):
    """A matrix has a negative determinant: it mirrors space, which no rotation does (often a
    left/right-handed mix-up)."""

    code = "improper-rotation"
    title = "Matrix is a reflection (determinant -1)"


class SingularMatrixError(RotationError):
    """A matrix flattens space (determinant negligible against its entries); no rotation is near
    it."""

    code = "singular-matrix"
    title = "Matrix is singular"


class NotAffineError(RotationError):
    """A 4x4 matrix's last column (row convention) is not (0, 0, 0, 1): it is projective."""

    code = "not-affine"
    title = "4x4 matrix is not an affine transform"


class ShearError(RotationError):
    """A transform's axes are not perpendicular: no scale, rotation and translation give it."""

    code = "shear"
    title = "Transform has shear"


class ReflectionError(RotationError):
    """A transform mirrors space (det < 0) and the request does not say which axis to negate."""

    code = "reflection"
    title = "Transform contains a reflection"


class KeyTimesError(RotationError):
    """Key times are not strictly increasing, or too far apart to subtract in float64."""

    code = "invalid-key-times"
    title = "Invalid key times"


class OutOfRangeError(RotationError):
    """A sample time lies outside the keys' span and extrapolation is "error"."""

    code = "out-of-range"
    title = "Time outside the keys"


class SplineDivergenceError(RotationError):
    """The spline's fixed-point iteration for the angular rates at the keys did not settle, so
    its angular acceleration would jump at a key (it would not be C2): the keys turn too much
    for their spacing. scipy's RotationSpline returns such splines without a word."""

    code = "spline-diverged"
    title = "Spline did not converge"


class InvalidSequenceError(RotationError):
    """An Euler sequence is not three lowercase axes without repeats in a row, or the frame is
    unknown."""

    code = "invalid-sequence"
    title = "Invalid Euler sequence"


class InvalidAxesError(RotationError):
    """An axis system is not three letters from R/L, U/D and F/B with each pair used once."""

    code = "invalid-axes"
    title = "Invalid axis system"


class InvalidInertiaError(RotationError):
    """The inertia is not a symmetric positive-definite tensor (or positive principal moments),
    or its principal moments are so far apart (a ratio beyond ~1e308) that float64 cannot
    integrate the motion."""

    code = "invalid-inertia"
    title = "Inertia is not symmetric positive definite"


class LengthMismatchError(ShapeError):
    """Lists that go together item by item have different lengths (a list of one item
    broadcasts where the operation says so)."""

    code = "length-mismatch"
    title = "Lists of different lengths"


class InvalidWeightsError(RotationError):
    """Weights must be non-negative and not all zero."""

    code = "invalid-weights"
    title = "Invalid weights"


class NotUniqueError(RotationError):
    """The answer is not unique, so none is given: vector pairs that are all parallel leave the
    turn about their direction undetermined; rotations whose weighted mean is balanced between
    two or more equally good rotations have no single mean."""

    code = "not-unique"
    title = "The answer is not unique"


class DavenportAxesError(RotationError):
    """Davenport angles need three axes with each one perpendicular to the next (first and
    second, second and third), to within 1e-7 once normalised, as scipy's from_davenport."""

    code = "invalid-davenport-axes"
    title = "Invalid Davenport axes"


def first_index(bad: NDArray[np.bool_]) -> tuple[int, ...]:
    """Batch index of the first True entry of ``bad`` (``()`` for a 0-d mask)."""
    if bad.ndim == 0:
        return ()
    return tuple(int(i) for i in np.unravel_index(int(np.argmax(bad)), bad.shape))


def where(index: tuple[int, ...]) -> str:
    """Human-readable suffix for a batch index, e.g. ``" (item 3)"``."""
    if not index:
        return ""
    return f" (item {', '.join(map(str, index))})"
