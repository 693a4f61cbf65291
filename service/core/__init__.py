"""The rotation maths as a NumPy library: no web framework is imported here.

One module per representation (and ``geometry`` for rotations fitted to data); the unit
quaternion (w, x, y, z) is the hub they all convert through. Every function works on batches
(leading axes) without Python loops per item; ``single`` holds the scalar twins of the
conversions for one rotation. Domain errors are
:class:`~service.core.errors.RotationError` subclasses (themselves ``ValueError``).

``__all__`` is the public surface: the web layer imports nothing else (``_arrays`` is private).
"""

from . import (
    axes,
    axis_angle,
    davenport,
    errors,
    euler,
    geometry,
    interpolation,
    matrix,
    motion,
    mrp,
    quaternion,
    rigid_body,
    single,
    transform,
)
from ._arrays import TINY, Array, all_finite, safe_norm
from .errors import RotationError

__all__ = [
    "TINY",
    "Array",
    "RotationError",
    "all_finite",
    "axes",
    "axis_angle",
    "davenport",
    "errors",
    "euler",
    "geometry",
    "interpolation",
    "matrix",
    "motion",
    "mrp",
    "quaternion",
    "rigid_body",
    "safe_norm",
    "single",
    "transform",
]
