"""Slerp between two rotations, and keyframe timelines."""

from __future__ import annotations

from typing import Any

import numpy as np
from fastapi import APIRouter
from pydantic import BaseModel

from ...config import Settings
from ...core import interpolation, quaternion
from ...core._arrays import Array
from ...core.errors import RotationError
from ...core.interpolation import Extrapolation, Method
from ..conventions import CONVENTIONS_DOC, resolve
from ..errors import ApiError, Loc, item, located
from ..operations import Binary, binary_example, operation
from ..rotations import check_count, points_in, render, request_points, to_quaternions
from ..schemas.interpolation import (
    KeyframesRequest,
    KeyframesResponse,
    SlerpRequest,
    SlerpResponse,
)

router = APIRouter(prefix="/v1", tags=["interpolation"])

INTERPOLATION_DOC = (
    CONVENTIONS_DOC
    + """
**Interpolation.** Quaternion slerp, q(t) = q₀ (q₀⁻¹ q₁)ᵗ, turns about one axis at a constant
rate, so equal steps in t give equal angles (the design document's closing section); it takes the
shorter arc (at most half a turn), so keys q and −q (the same rotation) stay put. `cardan_lerp`,
the Cardan angles interpolated linearly, is offered only to show the uneven steps the document
warns about. Times outside the keys are an error unless `extrapolation` is `clamp` (hold the end
key) or `extrapolate` (keep turning at the end key's angular velocity).
"""
)

Z90 = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90}


def _one_of(body: BaseModel, first: str, second: str) -> str:
    """Which of two alternative fields the client set; a validation error unless exactly one."""
    given = [name for name in (first, second) if name in body.model_fields_set]
    if len(given) == 1:
        return given[0]
    if given:
        msg = f"give `{first}` or `{second}`, not both"
        raise ApiError("validation-error", msg, [item(("body", second), msg, "one_of")])
    msg = f"give `{first}` or `{second}`"
    raise ApiError("validation-error", msg, [item(("body", first), msg, "missing")])


def _loc(error: RotationError) -> Loc:
    """JSON path of a domain error of core.interpolation, from its ``field`` and ``index``."""
    if error.field == "time":
        return ("body", "keys", *error.index, "time")
    return ("body", error.field or "times", *error.index)


def _sample(
    keys: Array,
    key_times: Any,
    times: Array,
    method: Method,
    extrapolation: Extrapolation,
    shortest: bool = True,
) -> tuple[Array, Array]:
    try:
        return interpolation.sample(
            keys, key_times, times, method=method, extrapolation=extrapolation, shortest=shortest
        )
    except RotationError as exc:
        raise located(exc, _loc(exc)) from None


def _frames_asked(body: SlerpRequest) -> int:
    return body.frames if "frames" in body.model_fields_set else len(body.times)


@operation(
    router,
    "/slerp",
    request=SlerpRequest,
    # up to max_frames frames x max_frame_points points can take a second; a few frames, no
    offload=lambda b: _frames_asked(b) > 500 or _frames_asked(b) * len(request_points(b)) > 100_000,
    binary=Binary(
        result=lambda payload: np.stack(
            [frame.get("points", np.empty((0, 3))) for frame in payload["frames"]]
        ),
        example=binary_example(
            "/v1/slerp",
            '{"start": {"type": "cardan", "angles": [0, 0, 0]}, '
            '"end": {"type": "cardan", "angles": [0, 0, 1]}, "frames": 5}',
        ),
        shape="shape (frames, n, 3): every frame's points",
    ),
    response=SlerpResponse,
    summary="Interpolate between two rotations",
    description="Frames from `start` (t = 0) to `end` (t = 1): `frames` equally spaced ones, "
    "both ends included, or one per entry of `times`. `method`: `slerp` (default), `nlerp` or "
    "`cardan_lerp` (comparison only). Each frame reports its angle from `start`; with "
    "`points`, also those points rotated by the frame's rotation. `path: direct` keeps the "
    "quaternions' signs as given (the long way round when their dot product is negative).\n"
    + INTERPOLATION_DOC,
    examples={
        "quarter-turn": {
            "summary": "A quarter turn about Z in 3 equal steps",
            "value": {
                "unit": "deg",
                "start": {"type": "cardan", "angles": [0, 0, 0]},
                "end": Z90,
                "frames": 4,
                "to": ["axis_angle"],
            },
        },
        "cardan-lerp-comparison": {
            "summary": "Linear Cardan angles: unequal steps between the same two rotations",
            "value": {
                "unit": "deg",
                "method": "cardan_lerp",
                "frames": 5,
                "to": ["cardan"],
                "start": {"type": "cardan", "angles": [0, 0, 0]},
                "end": {"type": "cardan", "angles": [90, 90, 0]},
            },
        },
        "points-at-times": {
            "summary": "A point carried along, at chosen times",
            "value": {
                "unit": "deg",
                "start": {"type": "cardan", "angles": [0, 0, 0]},
                "end": Z90,
                "times": [0, 0.5, 1],
                "points": [[1, 0, 0]],
                "to": ["quaternion"],
            },
        },
    },
)
def slerp(body: SlerpRequest, settings: Settings) -> dict[str, Any]:
    conv = resolve(body)
    if _one_of(body, "frames", "times") == "frames":
        check_count(body.frames, settings.max_frames, ("body", "frames"), "frames")
        times = np.linspace(0.0, 1.0, body.frames)
    else:
        check_count(len(body.times), settings.max_frames, ("body", "times"), "frames")
        times = np.array(body.times)
    carry = "points" in body.model_fields_set
    given = request_points(body)
    if carry:
        n = len(given)
        check_count(n, settings.max_points, ("body", "points"), "points")
        check_count(len(times) * n, settings.max_frame_points, ("body", "points"), "frame points")
    locs = [("body", "start"), ("body", "end")]
    ends = to_quaternions([body.start, body.end], locs, conv, settings)
    shortest = body.path == "shortest"
    q, _ = _sample(ends, [0.0, 1.0], times, body.method, body.extrapolation, shortest)
    angles = conv.angle_out(quaternion.angle_between(ends[0], q))
    frames = [
        {"t": t, "rotation": r, "angle": a}
        for t, r, a in zip(times.tolist(), render(q, conv, body.to), angles.tolist(), strict=True)
    ]
    if carry:  # every frame's points in one batched rotation: (frames, points, 3)
        points = quaternion.apply(q[:, None, :], points_in(given, conv)[None]) + 0.0
        for frame, p in zip(frames, points, strict=True):
            frame["points"] = p
    return {
        "frames": frames,
        "method": body.method,
        "path": body.path,
        "extrapolation": body.extrapolation,
        "conventions": conv.echo(),
    }


@operation(
    router,
    "/keyframes",
    request=KeyframesRequest,
    # up to max_keys keys (a spline solve) and max_frames rendered frames
    offload=lambda b: len(b.keys) > 500 or len(b.times) > 500 or "frame_rate" in b.model_fields_set,
    response=KeyframesResponse,
    summary="Sample a keyframe timeline",
    description="Rotations through `keys` (at least two, strictly increasing `time`), sampled "
    "at `times` or at `frame_rate` frames per unit of time from the first key to the last. "
    "`method`: `slerp` (default, piecewise: constant rate within a segment, the angular "
    "velocity jumps at keys), `spline` (C2: scipy's RotationSpline, a cubic in rotation-vector "
    "space with continuous angular velocity and acceleration), `nlerp`, or `cardan_lerp` "
    "(comparison only). Every frame carries its angular velocity, in the angle unit per unit of "
    "time, about the world axes (default) or the body's own (`angular_velocity_frame`).\n"
    + INTERPOLATION_DOC,
    examples={
        "spline": {
            "summary": "A smooth (C2) path through three keys, 2 frames per second",
            "value": {
                "unit": "deg",
                "method": "spline",
                "frame_rate": 2,
                "to": ["quaternion"],
                "keys": [
                    {"time": 0, "rotation": {"type": "cardan", "angles": [0, 0, 0]}},
                    {"time": 1, "rotation": Z90},
                    {"time": 2, "rotation": {"type": "cardan", "angles": [90, 0, 90]}},
                ],
            },
        },
        "clamped-times": {
            "summary": "Piecewise slerp at given times, holding the last key after the end",
            "value": {
                "unit": "deg",
                "times": [0.5, 1.5, 3],
                "extrapolation": "clamp",
                "to": ["axis_angle"],
                "keys": [
                    {"time": 0, "rotation": {"type": "cardan", "angles": [0, 0, 0]}},
                    {"time": 2, "rotation": Z90},
                ],
            },
        },
    },
)
def keyframes(body: KeyframesRequest, settings: Settings) -> dict[str, Any]:
    check_count(len(body.keys), settings.max_keys, ("body", "keys"), "keys")
    conv = resolve(body)
    try:
        key_times = interpolation.check_times([k.time for k in body.keys])
    except RotationError as exc:
        raise located(exc, _loc(exc)) from None
    if _one_of(body, "times", "frame_rate") == "times":
        check_count(len(body.times), settings.max_frames, ("body", "times"), "frames")
        times = np.array(body.times)
    else:
        start, stop = float(key_times[0]), float(key_times[-1])
        count = interpolation.frame_count(stop - start, body.frame_rate)
        check_count(count, settings.max_frames, ("body", "frame_rate"), "frames")
        times = interpolation.frame_times(start, stop, body.frame_rate)
    locs = [("body", "keys", i, "rotation") for i in range(len(body.keys))]
    keys = to_quaternions([k.rotation for k in body.keys], locs, conv, settings)
    q, omega = _sample(keys, key_times, times, body.method, body.extrapolation)
    if body.angular_velocity_frame == "world":
        omega = quaternion.apply(q, omega)
    omega = conv.angle_out(omega) + 0.0  # + 0.0: no -0.0 in outputs
    frames = [
        {"time": t, "rotation": r, "angular_velocity": w}
        for t, r, w in zip(times.tolist(), render(q, conv, body.to), omega.tolist(), strict=True)
    ]
    return {
        "frames": frames,
        "method": body.method,
        "extrapolation": body.extrapolation,
        "angular_velocity_frame": body.angular_velocity_frame,
        "conventions": conv.echo(),
    }
