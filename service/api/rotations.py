"""Request rotations -> quaternions (vectorised per type) and quaternions -> requested outputs.

This is where the request's conventions meet the core: units, the row/column switch (passed to the
core, which makes it), and handedness. Input rotations are converted to the *output* coordinate
system at once (q -> S q S mirrors z), so everything computed afterwards is already in it.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..config import Settings
from ..core import axis_angle, euler, handedness, matrix, quaternion
from ..core._arrays import Array
from ..core.errors import RotationError
from .conventions import Conventions
from .errors import Loc, limit_exceeded, located
from .schemas.common import (
    AxisAngleIn,
    CardanIn,
    EulerFrame,
    EulerIn,
    EulerSequence,
    MatrixIn,
    OutputForm,
    QuaternionIn,
    RotationIn,
    RotationVectorIn,
)


def _group_quaternions(
    kind: type, items: list[Any], conv: Conventions, settings: Settings
) -> Array:
    """Quaternions of rotations that all have the same type (and Euler sequence/frame, or
    orthonormalize flag), in one vectorised call."""
    if kind is CardanIn:
        return euler.cardan_to_quaternion(conv.angle_in([r.angles for r in items]))
    if kind is EulerIn:
        first = items[0]
        return euler.to_quaternion(
            conv.angle_in([r.angles for r in items]), first.sequence, first.frame
        )
    if kind is AxisAngleIn:
        return axis_angle.to_quaternion(
            [r.axis for r in items], conv.angle_in([r.angle for r in items])
        )
    if kind is RotationVectorIn:
        return axis_angle.rotvec_to_quaternion(conv.angle_in([r.vector for r in items]))
    if kind is QuaternionIn:
        return quaternion.normalize([(r.w, r.x, r.y, r.z) for r in items])
    if kind is MatrixIn:
        M = matrix.check(
            [r.matrix for r in items],
            tolerance=settings.matrix_tolerance,
            orthonormalize=items[0].orthonormalize,
        )
        return matrix.to_quaternion(M, vectors=conv.vectors)
    raise TypeError(f"unknown rotation type {kind}")  # pragma: no cover - schema forbids it


def _group_key(rotation: RotationIn) -> tuple[Any, ...]:
    if isinstance(rotation, EulerIn):
        return (EulerIn, rotation.sequence, rotation.frame)
    if isinstance(rotation, MatrixIn):
        return (MatrixIn, rotation.orthonormalize)
    return (type(rotation),)


def to_quaternions(
    rotations: Sequence[RotationIn], locs: Sequence[Loc], conv: Conventions, settings: Settings
) -> Array:
    """Unit quaternions (n, 4) of request rotations, in the output handedness.

    ``locs[i]`` is the JSON path of ``rotations[i]``; a domain error is reported there.
    """
    groups: dict[tuple[Any, ...], list[int]] = defaultdict(list)
    for i, rotation in enumerate(rotations):
        groups[_group_key(rotation)].append(i)
    q = np.empty((len(rotations), 4))
    failures: list[tuple[int, RotationError]] = []
    for key, members in groups.items():
        try:
            q[members] = _group_quaternions(key[0], [rotations[i] for i in members], conv, settings)
        except RotationError as exc:
            failures.append((members[exc.index[0]] if exc.index else members[0], exc))
    if failures:  # report the first bad rotation in request order, whatever its type
        position, first = min(failures, key=lambda f: f[0])
        field = () if first.field in (None, "quaternion") else (first.field,)
        raise located(first, (*locs[position], *field))
    return handedness.mirror_quaternion(q) if conv.mirrored else q


def to_quaternion(rotation: RotationIn, loc: Loc, conv: Conventions, settings: Settings) -> Array:
    """Unit quaternion (4,) of one request rotation, in the output handedness."""
    q: Array = to_quaternions([rotation], [loc], conv, settings)[0]
    return q


def check_count(count: int, limit: int, loc: Loc, what: str) -> None:
    """413 before any work when a request holds more items than the settings allow."""
    if count > limit:
        raise limit_exceeded(loc, what, count, limit)


def points_in(points: Sequence[Sequence[float]], conv: Conventions) -> Array:
    """Request points as an (n, 3) array in the output handedness."""
    p: Array = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return handedness.mirror_points(p) if conv.mirrored else p


def request_points(body: Any) -> Any:
    """A request's ``points``: the binary body's (n, 3) array if it came as one, else the JSON
    list (see api/operations.py). Use ``len()`` for limits and :func:`points_in` for the maths."""
    return body._arrays.get("points", body.points)


def render(q: Array, conv: Conventions, forms: Sequence[OutputForm]) -> list[dict[str, Any]]:
    """Requested output forms of unit quaternions (n, 4), one dict per rotation."""
    q = quaternion.canonical(q) + 0.0  # + 0.0 turns -0.0 into 0.0 throughout the outputs
    columns: dict[str, list[Any]] = {}
    # Each intermediate is computed once: Cardan angles are the Euler xyz extrinsic ones (the
    # default Euler output), and the rotation vector is the axis times the angle.
    extracted: dict[tuple[str, str], tuple[Array, Any]] = {}

    def angles_of(sequence: EulerSequence, frame: EulerFrame) -> tuple[list[Any], list[bool]]:
        if (sequence, frame) not in extracted:
            extracted[sequence, frame] = euler.from_quaternion(q, sequence, frame)
        angles, lock = extracted[sequence, frame]
        return conv.angle_out(angles).tolist(), lock.tolist()

    if "quaternion" in forms:
        columns["quaternion"] = [dict(zip("wxyz", row, strict=True)) for row in q.tolist()]
    if "matrix" in forms:
        columns["matrix"] = matrix.from_quaternion(q, vectors=conv.vectors).tolist()
    if "cardan" in forms:
        columns["cardan"] = [
            {"angles": a, "gimbal_lock": g}
            for a, g in zip(*angles_of("xyz", "extrinsic"), strict=True)
        ]
    if "euler" in forms:
        spec = {"sequence": conv.euler_sequence, "frame": conv.euler_frame}
        columns["euler"] = [
            {**spec, "angles": a, "gimbal_lock": g}
            for a, g in zip(*angles_of(conv.euler_sequence, conv.euler_frame), strict=True)
        ]
    if "axis_angle" in forms or "rotation_vector" in forms:
        axis, angle = axis_angle.from_quaternion(q)
        if "axis_angle" in forms:
            columns["axis_angle"] = [
                {"axis": a, "angle": t}
                for a, t in zip(axis.tolist(), conv.angle_out(angle).tolist(), strict=True)
            ]
        if "rotation_vector" in forms:
            columns["rotation_vector"] = conv.angle_out(axis * angle[..., None]).tolist()
    names = list(columns)
    return [dict(zip(names, values, strict=True)) for values in zip(*columns.values(), strict=True)]


def render_one(q: Array, conv: Conventions, forms: Sequence[OutputForm]) -> dict[str, Any]:
    """Requested output forms of one unit quaternion (4,)."""
    return render(q[None, :], conv, forms)[0]
