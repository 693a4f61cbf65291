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
    """Base class: the input does not describe a valid rotation or operation."""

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
    code = "invalid-shape"
    title = "Array has the wrong shape"


class NonFiniteError(RotationError):
    code = "non-finite"
    title = "Non-finite number"


class ZeroNormError(RotationError):
    code = "zero-norm"
    title = "Zero-length quaternion or axis"


class NotOrthogonalError(RotationError):
    code = "not-orthogonal"
    title = "Matrix is not orthonormal"


class ImproperRotationError(RotationError):
    code = "improper-rotation"
    title = "Matrix is a reflection (determinant -1)"


class SingularMatrixError(RotationError):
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


class InvalidSequenceError(RotationError):
    code = "invalid-sequence"
    title = "Invalid Euler sequence"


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
