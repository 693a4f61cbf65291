"""Helpers that write rotations (and the other structured inputs) the way the service reads them.

Each helper returns a plain JSON-ready dict (a ``TypedDict``, so mypy checks its use), in the
request's conventions: angles are in the request's ``unit`` (radians unless ``unit="deg"``),
vectors and matrices in its coordinate system and ``vectors`` convention. Numbers may be Python
or NumPy numbers; vectors and matrices any array-like of the right shape (checked here, with a
``ValueError``; everything else, such as a zero axis, is the service's to judge).

The forms, as the service's docs/conventions.md defines them:

=====================  =============================================================
``cardan(x, y, z)``    X, then Y, then Z about the fixed axes (v' = v Rx Ry Rz, rows)
``euler(seq, angles)`` any of the 12 sequences, ``frame="extrinsic"`` or ``"intrinsic"``
``axis_angle(a, t)``   angle ``t`` about axis ``a`` (any non-zero length)
``rotation_vector(v)`` axis times angle
``quaternion(w, ...)`` scalar first: w + xi + yj + zk (normalised by the service)
``matrix(m)``          3x3, in the request's ``vectors`` convention
=====================  =============================================================

``quaternions(array, order=...)`` is a batch of quaternions held as one (N, 4) array; the
component order must be named, because NumPy arrays of quaternions come both ways (scipy's
``as_quat()`` is x, y, z, w by default).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal, NotRequired, TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

Frame = Literal["extrinsic", "intrinsic"]
Order = Literal["wxyz", "xyzw"]
Number = float | int | np.floating[Any] | np.integer[Any]


class Cardan(TypedDict):
    type: Literal["cardan"]
    angles: list[float]


class Euler(TypedDict):
    type: Literal["euler"]
    sequence: NotRequired[str]
    frame: NotRequired[Frame]
    angles: list[float] | dict[str, float]


class AxisAngle(TypedDict):
    type: Literal["axis_angle"]
    axis: list[float]
    angle: float


class RotationVector(TypedDict):
    type: Literal["rotation_vector"]
    vector: list[float]


class Quaternion(TypedDict):
    type: Literal["quaternion"]
    w: float
    x: float
    y: float
    z: float


class Matrix(TypedDict):
    type: Literal["matrix"]
    matrix: list[list[float]]
    orthonormalize: NotRequired[bool]


class Ypr(TypedDict):
    type: Literal["ypr"]
    yaw: float
    pitch: float
    roll: float


class Mrp(TypedDict):
    type: Literal["mrp"]
    vector: list[float]


class Davenport(TypedDict):
    type: Literal["davenport"]
    axes: list[list[float]]
    frame: Frame
    angles: list[float]


class Srt(TypedDict):
    type: Literal["srt"]
    rotation: Mapping[str, object]
    scale: NotRequired[list[float]]
    translation: NotRequired[list[float]]


class TransformMatrix(TypedDict):
    type: Literal["matrix"]
    matrix: list[list[float]]


class Key(TypedDict):
    time: float
    rotation: Mapping[str, object]


class Step(TypedDict):
    rotation: Mapping[str, object]
    repeat: int
    frame: NotRequired[Literal["world", "body"]]


class Segment(TypedDict):
    omega: list[float]
    steps: int


def _floats(value: ArrayLike, shape: tuple[int, ...], name: str) -> NDArray[np.float64]:
    array = np.asarray(value, dtype=np.float64)
    if array.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, not {array.shape}")
    return array


def _vector(value: ArrayLike, name: str, n: int = 3) -> list[float]:
    values: list[float] = _floats(value, (n,), name).tolist()
    return values


def _matrix(value: ArrayLike, name: str, n: int) -> list[list[float]]:
    rows: list[list[float]] = _floats(value, (n, n), name).tolist()
    return rows


def cardan(x: Number, y: Number, z: Number) -> Cardan:
    """Cardan angles: about X by ``x``, then Y by ``y``, then Z by ``z``, fixed axes."""
    return {"type": "cardan", "angles": [float(x), float(y), float(z)]}


def euler(
    sequence: str | None, angles: ArrayLike | Mapping[str, Number], *, frame: Frame | None = None
) -> Euler:
    """Euler angles in ``sequence`` order (lowercase axes, e.g. ``"zyx"``), ``frame``
    ``"extrinsic"`` (fixed axes) or ``"intrinsic"`` (moving axes).

    ``angles`` may also be a mapping keyed by axis, ``{"x": .., "y": .., "z": ..}`` (Tait-Bryan
    sequences). ``sequence=None`` or no ``frame`` leave them to the request's preset, for
    servers whose presets define an Euler convention (API v1 part 2); others answer 422.
    """
    spec: Euler
    if isinstance(angles, Mapping):
        spec = {"type": "euler", "angles": {str(k): float(v) for k, v in angles.items()}}
    else:
        spec = {"type": "euler", "angles": _vector(angles, "euler angles")}
    if sequence is not None:
        spec["sequence"] = sequence
    if frame is not None:
        spec["frame"] = frame
    return spec


def axis_angle(axis: ArrayLike, angle: Number) -> AxisAngle:
    """Rotation by ``angle`` about ``axis`` (any non-zero length)."""
    return {"type": "axis_angle", "axis": _vector(axis, "axis"), "angle": float(angle)}


def rotation_vector(vector: ArrayLike) -> RotationVector:
    """A rotation vector: the unit axis times the angle (in the request's unit)."""
    return {"type": "rotation_vector", "vector": _vector(vector, "rotation vector")}


def quaternion(w: Number, x: Number, y: Number, z: Number) -> Quaternion:
    """The quaternion w + xi + yj + zk, scalar first (Hamilton product, v' = q v q̄)."""
    return {"type": "quaternion", "w": float(w), "x": float(x), "y": float(y), "z": float(z)}


def matrix(m: ArrayLike, *, orthonormalize: bool = False) -> Matrix:
    """A 3x3 rotation matrix in the request's ``vectors`` convention (rows v' = v M by
    default). ``orthonormalize=True`` lets the service replace a slightly off matrix by the
    nearest rotation instead of rejecting it."""
    spec: Matrix = {"type": "matrix", "matrix": _matrix(m, "matrix", 3)}
    if orthonormalize:
        spec["orthonormalize"] = True
    return spec


def ypr(yaw: Number, pitch: Number, roll: Number) -> Ypr:
    """Yaw, pitch and roll as the request's preset defines them (API v1 part 2)."""
    return {"type": "ypr", "yaw": float(yaw), "pitch": float(pitch), "roll": float(roll)}


def mrp(vector: ArrayLike) -> Mrp:
    """Modified Rodrigues parameters: axis times tan(angle / 4) (API v1 part 2)."""
    return {"type": "mrp", "vector": _vector(vector, "mrp vector")}


def davenport(axes: ArrayLike, angles: ArrayLike, *, frame: Frame) -> Davenport:
    """Angles about three given axes (rows of ``axes``), as scipy's ``from_davenport``
    (API v1 part 2)."""
    return {"type": "davenport", "axes": _matrix(axes, "davenport axes", 3), "frame": frame,
            "angles": _vector(angles, "davenport angles")}  # fmt: skip


@dataclass(frozen=True, eq=False)
class Quaternions:
    """A batch of quaternions, one per row of ``wxyz`` (N, 4), scalar first. Accepted wherever a
    list of rotations is (``rotations=``); large batches to ``convert`` travel as binary."""

    wxyz: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.wxyz)

    def to_json(self) -> list[Quaternion]:
        return [
            {"type": "quaternion", "w": w, "x": x, "y": y, "z": z}
            for w, x, y, z in self.wxyz.tolist()
        ]


def quaternions(array: ArrayLike, *, order: Order) -> Quaternions:
    """N quaternions from an (N, 4) array whose columns are in ``order``: ``"wxyz"`` (scalar
    first, as the service, transforms3d and Eigen's coefficients constructor) or ``"xyzw"``
    (scalar last, as scipy's ``as_quat()``, Unity, three.js and ROS messages)."""
    q = np.asarray(array, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != 4:
        raise ValueError(f"quaternions must have shape (N, 4), not {q.shape}")
    if order == "xyzw":
        q = q[:, [3, 0, 1, 2]]
    elif order != "wxyz":
        raise ValueError(f"order must be 'wxyz' or 'xyzw', not {order!r}")
    return Quaternions(np.ascontiguousarray(q))


def srt(
    rotation: Mapping[str, object],
    *,
    scale: ArrayLike | None = None,
    translation: ArrayLike | None = None,
) -> Srt:
    """A 4x4 transform by its parts: scale, then ``rotation``, then translate."""
    spec: Srt = {"type": "srt", "rotation": rotation}
    if scale is not None:
        spec["scale"] = _vector(scale, "scale")
    if translation is not None:
        spec["translation"] = _vector(translation, "translation")
    return spec


def transform_matrix(m: ArrayLike) -> TransformMatrix:
    """A 4x4 affine transform matrix in the request's ``vectors`` convention."""
    return {"type": "matrix", "matrix": _matrix(m, "transform matrix", 4)}


def key(time: Number, rotation: Mapping[str, object]) -> Key:
    """A keyframe for ``keyframes``: ``rotation`` at ``time``."""
    return {"time": float(time), "rotation": rotation}


def step(
    rotation: Mapping[str, object], repeat: int, *, frame: Literal["world", "body"] | None = None
) -> Step:
    """A step of ``trajectory``: ``rotation`` applied ``repeat`` times."""
    spec: Step = {"rotation": rotation, "repeat": int(repeat)}
    if frame is not None:
        spec["frame"] = frame
    return spec


def segment(omega: ArrayLike, steps: int) -> Segment:
    """A piece of a piecewise-constant angular velocity for ``integrate``."""
    return {"omega": _vector(omega, "omega"), "steps": int(steps)}


Rotation = Mapping[str, object]
Rotations = Sequence[Mapping[str, object]] | Quaternions
