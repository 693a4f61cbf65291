"""Slerp between two rotations, and keyframe timelines."""

from __future__ import annotations

from typing import Annotated, Any

import numpy as np
from fastapi import APIRouter, Body

from ...config import Settings
from ...core import Array, interpolation, quaternion
from ..conventions import CONVENTIONS_DOC, Conventions, resolve
from ..errors import INDEX, check_count, sources
from ..openapi import PROBLEMS
from ..routing import AppSettings, Binary, OperationRoute, binary_example, serving
from ..schemas.interpolation import (
    KeyFrameOut,
    KeyframesRequest,
    KeyframesResponse,
    SlerpFrame,
    SlerpRequest,
    SlerpResponse,
)
from ..svg import POINT_PATHS

router = APIRouter(prefix="/v1", tags=["interpolation"], route_class=OperationRoute)

INTERPOLATION_DOC = (
    CONVENTIONS_DOC
    + """
**Interpolation.** Quaternion slerp, q(t) = q₀ (q₀⁻¹ q₁)ᵗ, turns about one axis at a constant
rate, so equal steps in t give equal angles (the design document's closing section); it takes the
shorter arc (at most half a turn), so keys q and −q (the same rotation) stay put. `cardan_lerp`,
the Cardan angles interpolated linearly, is offered only to show the uneven steps the document
warns about. Times outside the keys are an error unless `extrapolation` is `clamp` (hold the end
key) or `extrapolate` (keep turning at the end key's angular velocity).

**Axes.** Key and end rotations given in `axes` are interpolated in `output_axes` (P R Pᵀ; slerp
and the spline commute with the change of axes), carried points come out as P v, and angular
velocities, world or body, are axial vectors, det(P) P ω. `cardan_lerp` interpolates the Cardan
angles of the output axes.
"""
)

Z90 = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90}


def _frames_asked(body: SlerpRequest) -> int:
    return body.frames if "frames" in body.model_fields_set else len(body.times)


SLERP_EXAMPLES = {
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
}


def _frame_points(payload: Any) -> Array:
    return np.stack([frame.get("points", np.empty((0, 3))) for frame in payload["frames"]])


FRAME_POINTS = Binary(
    result=_frame_points,
    example=binary_example(
        "/v1/slerp",
        '{"start": {"type": "cardan", "angles": [0, 0, 0]}, '
        '"end": {"type": "cardan", "angles": [0, 0, 1]}, "frames": 5}',
    ),
    shape="shape (frames, n, 3): every frame's points",
)
KEYFRAME_POINTS = Binary(
    result=_frame_points,
    example=binary_example(
        "/v1/keyframes",
        '{"keys": [{"time": 0, "rotation": {"type": "cardan", "angles": [0, 0, 0]}}, '
        '{"time": 1, "rotation": {"type": "cardan", "angles": [0, 0, 1]}}], "frame_rate": 4}',
    ),
    shape="shape (frames, n, 3): every frame's points",
)


def _carried(body: SlerpRequest | KeyframesRequest, frames: int, settings: Settings) -> bool:
    """Whether the frames carry points; their limits checked before any work."""
    if "points" not in body.model_fields_set:
        return False
    n = len(body.points)
    check_count(n, settings.max_points, ("body", "points"), "points")
    check_count(frames * n, settings.max_frame_points, ("body", "points"), "frame points")
    return True


def _frame_points_of(conv: Conventions, q: Array, points: Array) -> Array:
    """Every frame's points in one batched rotation: (frames, points, 3)."""
    return conv.points_out(quaternion.apply(q[:, None, :], conv.points(points)[None]))


@router.post(
    "/slerp",
    summary="Interpolate between two rotations",
    description="Frames from `start` (t = 0) to `end` (t = 1): `frames` equally spaced ones, "
    "both ends included, or one per entry of `times`. `method`: `slerp` (default), `nlerp` or "
    "`cardan_lerp` (comparison only). Each frame reports its angle from `start`; with "
    "`points`, also those points rotated by the frame's rotation. `path: direct` keeps the "
    "quaternions' signs as given (the long way round when their dot product is negative).\n"
    + INTERPOLATION_DOC,
    responses=PROBLEMS,
)
@serving(
    binary=FRAME_POINTS,
    # up to max_frames frames x max_frame_points points can take a second; a few frames, no
    offload=lambda b: _frames_asked(b) > 500 or _frames_asked(b) * len(b.points) > 100_000,
    renderings=(POINT_PATHS,),
)
def slerp(
    body: Annotated[SlerpRequest, Body(openapi_examples=SLERP_EXAMPLES)], settings: AppSettings
) -> SlerpResponse:
    conv = resolve(body)
    if "frames" in body.model_fields_set:
        check_count(body.frames, settings.max_frames, ("body", "frames"), "frames")
        times = np.linspace(0.0, 1.0, body.frames)
    else:
        check_count(len(body.times), settings.max_frames, ("body", "times"), "frames")
        times = np.array(body.times)
    carry = _carried(body, len(times), settings)
    ends = conv.rotations([body.start, body.end], [("body", "start"), ("body", "end")], settings)
    q, _ = interpolation.sample(
        ends, [0.0, 1.0], times, method=body.method, extrapolation=body.extrapolation,
        shortest=body.path == "shortest",
    )  # fmt: skip
    angles = conv.angles_out(quaternion.angle_between(ends[0], q)).tolist()
    frames: list[SlerpFrame] = [
        {"t": t, "rotation": r, "angle": a}
        for t, r, a in zip(times.tolist(), conv.render(q, body.to), angles, strict=True)
    ]
    if carry:
        for frame, p in zip(frames, _frame_points_of(conv, q, body.points), strict=True):
            frame["points"] = p
    return {
        "frames": frames,
        "method": body.method,
        "path": body.path,
        "extrapolation": body.extrapolation,
        "conventions": conv.echo(),
    }


KEYFRAMES_EXAMPLES = {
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
    "spline-with-points": {
        "summary": "A spline's frames carrying a point, with angular accelerations",
        "value": {
            "method": "spline",
            "times": [0.25, 0.5, 1.5],
            "points": [[1, 0, 0]],
            "to": ["quaternion"],
            "keys": [
                {"time": 0, "rotation": {"type": "cardan", "angles": [0, 0, 0]}},
                {"time": 1, "rotation": {"type": "cardan", "angles": [0, 0.5, 0]}},
                {"time": 2, "rotation": {"type": "cardan", "angles": [0.3, 0.5, 0.2]}},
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
}


@router.post(
    "/keyframes",
    summary="Sample a keyframe timeline",
    description="Rotations through `keys` (at least two, strictly increasing `time`), sampled "
    "at `times` or at `frame_rate` frames per unit of time from the first key to the last. "
    "`method`: `slerp` (default, piecewise: constant rate within a segment, the angular "
    "velocity jumps at keys), `spline` (C2: scipy's RotationSpline, a cubic in rotation-vector "
    "space with continuous angular velocity and acceleration), `nlerp`, or `cardan_lerp` "
    "(comparison only). Every frame carries its angular velocity, in the angle unit per unit of "
    "time, about the world axes (default) or the body's own (`angular_velocity_frame`); spline "
    "frames also their `angular_acceleration` (dω/dt, same frame, the angle unit per unit of "
    "time squared; 0 outside the keys with `clamp` or `extrapolate`). With `points`, every "
    "frame also carries them rotated by its rotation, as in /v1/slerp.\n\n"
    "**Spline.** The angular rates at the keys come from scipy's fixed-point iteration. scipy "
    "stops it after 10 solves, settled or not, and then silently returns a spline whose "
    "angular acceleration jumps at the keys; here it goes on (up to 100 solves) while scipy's "
    "own test fails, so where scipy's 10 solves settle the answers are scipy's, and where "
    "they do not the answer is the spline scipy defines. A timeline whose iteration never "
    "settles (keys that turn too much for their spacing: the acceleration would still jump "
    "by more than 1e-3 of its size at a key) is a 422 `spline-diverged` naming that key.\n"
    + INTERPOLATION_DOC,
    responses=PROBLEMS,
)
@serving(
    binary=KEYFRAME_POINTS,
    renderings=(POINT_PATHS,),  # frames carry points when the request has them
    # up to max_keys keys (a spline solve) and max_frames rendered frames (with their points)
    offload=lambda b: (
        len(b.keys) > 500
        or len(b.times) > 500
        or "frame_rate" in b.model_fields_set
        or len(b.times) * len(b.points) > 100_000
    ),
)
def keyframes(
    body: Annotated[KeyframesRequest, Body(openapi_examples=KEYFRAMES_EXAMPLES)],
    settings: AppSettings,
) -> KeyframesResponse:
    check_count(len(body.keys), settings.max_keys, ("body", "keys"), "keys")
    conv = resolve(body)
    with sources(time=("body", "keys", INDEX, "time")):
        key_times = interpolation.check_times([k.time for k in body.keys])
        if "times" in body.model_fields_set:
            check_count(len(body.times), settings.max_frames, ("body", "times"), "frames")
            times = np.array(body.times)
        else:
            start, stop = float(key_times[0]), float(key_times[-1])
            count = interpolation.frame_count(stop - start, body.frame_rate)
            check_count(count, settings.max_frames, ("body", "frame_rate"), "frames")
            times = interpolation.frame_times(start, stop, body.frame_rate)
        carry = _carried(body, len(times), settings)
        locs = [("body", "keys", i, "rotation") for i in range(len(body.keys))]
        keys = conv.rotations([k.rotation for k in body.keys], locs, settings)
        q, omega, alpha = interpolation.evaluate(
            keys, key_times, times, method=body.method, extrapolation=body.extrapolation
        )
    if body.angular_velocity_frame == "world":  # d/dt (q ω q̄) = q α q̄: the same rotation
        omega = quaternion.apply(q, omega)
        alpha = None if alpha is None else quaternion.apply(q, alpha)
    velocities = conv.angles_out(omega).tolist()
    frames: list[KeyFrameOut] = [
        {"time": t, "rotation": r, "angular_velocity": w}
        for t, r, w in zip(times.tolist(), conv.render(q, body.to), velocities, strict=True)
    ]
    if alpha is not None:
        for frame, a in zip(frames, conv.angles_out(alpha).tolist(), strict=True):
            frame["angular_acceleration"] = a
    if carry:
        for frame, p in zip(frames, _frame_points_of(conv, q, body.points), strict=True):
            frame["points"] = p
    return {
        "frames": frames,
        "method": body.method,
        "extrapolation": body.extrapolation,
        "angular_velocity_frame": body.angular_velocity_frame,
        "conventions": conv.echo(),
    }
