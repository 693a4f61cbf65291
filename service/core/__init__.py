"""The rotation maths as a NumPy library: no web framework is imported here.

One module per representation; the unit quaternion (w, x, y, z) is the hub they all convert
through. Every function works on batches (leading axes) without Python loops per item. Domain
errors are :class:`~service.core.errors.RotationError` subclasses (themselves ``ValueError``).
"""

from . import axis_angle, euler, handedness, matrix, quaternion
from .errors import RotationError

__all__ = ["RotationError", "axis_angle", "euler", "handedness", "matrix", "quaternion"]
