"""Step programs, motion samples, angular-velocity integration and the torque-free rigid body."""

from __future__ import annotations

from typing import Any

import numpy as np
from fastapi import APIRouter

from ...config import Settings
from ...core import axis_angle, handedness
from ...core import motion as kinematics
from ...core import rigid_body as dynamics
from ...core._arrays import TINY, safe_norm
from ...core.errors import RotationError
from ..conventions import CONVENTIONS_DOC, Conventions, resolve
from ..errors import located
from ..operations import operation
from ..rotations import check_count, points_in, render, to_quaternion, to_quaternions
from ..schemas.motion import (
    IntegrateBody,
    IntegrateRequest,
    IntegrateResponse,
    MotionRequest,
    MotionResponse,
    RigidBodyRequest,
    RigidBodyResponse,
    TrajectoryRequest,
    TrajectoryResponse,
)

router = APIRouter(prefix="/v1", tags=["motion"])

VECTORS_DOC = (
    CONVENTIONS_DOC
    + """
Positions and directions are read in `handedness` and written in `output_handedness` like
points, (x, y, z) -> (x, y, -z) between the two. Angular velocity and angular momentum are axial
vectors and map like rotation vectors, (x, y, z) -> (-x, -y, z); an inertia tensor I becomes
S I S with S = diag(1, 1, -1). Angular velocities are in the request's `unit` per unit time.
"""
)

FIGURE_1 = {
    "points": [[1, 0, 0]],
    "steps": [
        {"rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 0.3141592653589793},
         "repeat": 10},
        {"rotation": {"type": "axis_angle", "axis": [0, 1, 0], "angle": 0.3141592653589793},
         "repeat": 10},
    ],
}  # fmt: skip


def _placed(exc: RotationError, fields: tuple[str, ...]) -> Exception:
    """A core error about one of the request's top-level ``fields``, at its JSON path."""
    return located(exc, ("body", exc.field, *exc.index) if exc.field in fields else ("body",))


@operation(
    router,
    "/trajectory",
    request=TrajectoryRequest,
    response=TrajectoryResponse,
    summary="Points after every single application of repeated rotations",
    description="The design document's worked example (source code 1 and 2, figure 1): each "
    "step applies its `rotation` `repeat` times and a frame is recorded after every single "
    "application, so there are 1 + sum(repeat) frames, frame 0 being the input points. A step "
    "turns about the fixed world axes (`frame: world`, default: v' = v M_sofar M_step) or about "
    "the points' own axes as the earlier turns left them (`frame: body`). `method` follows "
    "either of the document's programs, q v q̄ (`quaternion`) or v M with the arbitrary-axis "
    "matrix (`matrix`); they agree to rounding. Applying a rotation j times is computed as one "
    "rotation by j times its angle, so no error accumulates along the frames.\n" + VECTORS_DOC,
    examples={
        "figure-1": {
            "summary": "Figure 1: 10 x π/10 about Z, then 10 x π/10 about Y, from (1, 0, 0)",
            "value": FIGURE_1,
        },
        "body-axes-in-degrees": {
            "summary": "90° about Z, then 90° about the points' own (turned) X, with rotations",
            "value": {
                "unit": "deg",
                "points": [[1, 0, 0], [0, 1, 0]],
                "method": "matrix",
                "steps": [
                    {"rotation": {"type": "cardan", "angles": [0, 0, 45]}, "repeat": 2},
                    {
                        "rotation": {"type": "axis_angle", "axis": [1, 0, 0], "angle": 90},
                        "repeat": 1,
                        "frame": "body",
                    },
                ],
                "to": ["quaternion"],
            },
        },
    },
    # 1,000,000 frame points at the limits take about 0.45 s to encode
    offload=lambda b: sum(s.repeat for s in b.steps) * max(1, len(b.points)) > 20_000,
)
def trajectory(body: TrajectoryRequest, settings: Settings) -> dict[str, Any]:
    conv = resolve(body)
    check_count(len(body.steps), settings.max_rotations, ("body", "steps"), "steps")
    count = 1 + sum(step.repeat for step in body.steps)
    check_count(count, settings.max_frames, ("body", "steps"), "frames")
    check_count(
        count * len(body.points), settings.max_frame_points, ("body", "points"), "frame points"
    )
    locs = [("body", "steps", i, "rotation") for i in range(len(body.steps))]
    q = to_quaternions([s.rotation for s in body.steps], locs, conv, settings)
    rotvecs = axis_angle.quaternion_to_rotvec(q)
    repeats = [s.repeat for s in body.steps]
    in_body = [s.frame == "body" for s in body.steps]
    points = points_in(body.points, conv)
    frames = kinematics.trajectory(points, rotvecs, repeats, in_body, method=body.method)
    result: dict[str, Any] = {"frames": frames + 0.0}  # + 0.0: no -0.0 in outputs
    if body.to:
        orientations = kinematics.program(rotvecs, repeats, in_body)
        result["rotations"] = render(orientations, conv, body.to)
    result.update(
        method=body.method,
        step_frames=[s.frame for s in body.steps],
        conventions=conv.echo(),
    )
    return result


@operation(
    router,
    "/motion",
    request=MotionRequest,
    response=MotionResponse,
    summary="Move a model along its forward axis while it turns (the document's samples)",
    description="The design document's source code 3 and 4, generalised. Each frame the model "
    "first moves `speed` along its current forward direction (`forward` in its own axes, "
    "default -Z, turned by its rotation and normalised), then turns by `turn`: about the fixed "
    "world axes (`frame: world`, default; sample 2's `M = M * RotAxis(axis, rot)` in row "
    "convention) or about its own axes (`frame: body`). Sample 1 is the turn Cardan "
    "(0, r, 0) from the identity: position += v (-sin ψ, 0, -cos ψ), then ψ += r. Returns "
    "steps + 1 frames (frame 0 is the initial pose), each with the position, the rotation in "
    "the forms of `to` and the 4x4 model matrix M = MR MP (translation in the last row in row "
    "convention, m[3][0..2] as sample 2 sets it).\n" + VECTORS_DOC,
    examples={
        "sample-1": {
            "summary": "Sample 1: speed 1, yaw 0.05 rad per frame, in the X-Z plane",
            "value": {
                "speed": 1,
                "turn": {"type": "cardan", "angles": [0, 0.05, 0]},
                "steps": 3,
                "to": ["cardan"],
            },
        },
        "sample-2": {
            "summary": "Sample 2: speed 10, 0.05 rad per frame about the world Y axis",
            "value": {
                "speed": 10,
                "turn": {"type": "axis_angle", "axis": [0, 1, 0], "angle": 0.05},
                "steps": 2,
                "to": ["quaternion"],
            },
        },
    },
    offload=lambda b: b.steps > 1000,  # 10,000 frames of all forms: about 0.35 s to render
)
def motion(body: MotionRequest, settings: Settings) -> dict[str, Any]:
    check_count(body.steps + 1, settings.max_frames, ("body", "steps"), "frames")
    conv = resolve(body)
    q = to_quaternions(
        [body.rotation, body.turn], [("body", "rotation"), ("body", "turn")], conv, settings
    )
    vectors = points_in([body.position, body.forward], conv)
    try:
        positions, rotations = kinematics.drive(
            vectors[0],
            q[0],
            vectors[1],
            body.speed,
            axis_angle.quaternion_to_rotvec(q[1]),
            body.steps,
            body.frame,
        )
    except RotationError as exc:
        raise _placed(exc, ("forward",)) from None
    positions += 0.0  # no -0.0 in outputs
    M = kinematics.model_matrix(rotations, positions, vectors=conv.vectors) + 0.0
    frames = [
        {"position": p, "rotation": r, "matrix": m}
        for p, r, m in zip(
            positions.tolist(), render(rotations, conv, body.to), M.tolist(), strict=True
        )
    ]
    return {"frames": frames, "frame": body.frame, "conventions": conv.echo()}


def _sampled(steps: int, every: int) -> np.ndarray:
    """Indices of the frames to return: every n-th one and always the last."""
    return np.unique(np.append(np.arange(0, steps + 1, min(every, steps + 1)), steps))


def _omega_in(omega: Any, conv: Conventions) -> np.ndarray:
    """Angular velocities (..., 3) in radians per time, in the output handedness (axial)."""
    w = conv.angle_in(omega)
    return handedness.mirror_axial(w) if conv.mirrored else w


@operation(
    router,
    "/integrate",
    request=IntegrateBody,
    response=IntegrateResponse,
    summary="Orientation frames from an angular velocity",
    description="Integrates the orientation under a constant angular velocity `omega` for "
    "`steps` steps of `dt`, or a piecewise-constant one given as `segments` "
    "(`{omega, steps}` each, in order). Each step is the exact exponential map: the rotation "
    "by angle |ω| dt about the axis ω/|ω|, which is the arbitrary-axis rotation matrix of the "
    "design document's section 4 (`radtomat`, the document's remark that an angular velocity "
    "vector drives the axis-angle matrix directly). k steps are one rotation by k |ω| dt, so "
    "every frame is exact: no first-order drift, no renormalisation. `frame: world` (default) "
    "reads ω in the fixed axes (q' = exp(ω dt) q), `frame: body` in the body's own axes "
    "(q' = q exp(ω dt)). Frames are at t = 0, dt, 2 dt, ...\n" + VECTORS_DOC,
    examples={
        "constant": {
            "summary": "π/2 rad/s about Z for 4 steps of 0.25 s: a quarter turn in all",
            "value": {"omega": [0, 0, 1.5707963267948966], "dt": 0.25, "steps": 4,
                      "to": ["axis_angle"]},
        },
        "segments": {
            "summary": "30°/s about the body's Y for 3 s, then about its X for 3 s",
            "value": {
                "unit": "deg",
                "frame": "body",
                "dt": 1.0,
                "segments": [{"omega": [0, 30, 0], "steps": 3}, {"omega": [30, 0, 0], "steps": 3}],
                "to": ["cardan"],
            },
        },
    },
    # 100,000 frames of all forms: about 3 s to render
    offload=lambda b: sum(s.steps for s in getattr(b, "segments", [b])) > 1000,
)  # fmt: skip
def integrate(body: Any, settings: Settings) -> dict[str, Any]:
    if isinstance(body, IntegrateRequest):
        omega, steps, loc = [body.omega], [body.steps], ("body", "steps")
    else:
        omega, steps = [s.omega for s in body.segments], [s.steps for s in body.segments]
        loc = ("body", "segments")
    check_count(sum(steps), settings.max_steps, loc, "steps")
    keep = _sampled(sum(steps), body.every)
    check_count(len(keep) - 1, settings.max_frames, ("body", "every"), "frames after the first")
    conv = resolve(body)
    q0 = to_quaternion(body.rotation, ("body", "rotation"), conv, settings)
    try:
        q = kinematics.integrate(q0, _omega_in(omega, conv), steps, body.dt, body.frame)
    except RotationError as exc:
        raise _placed(exc, ("dt",)) from None
    frames = [
        {"t": t, "rotation": r}
        for t, r in zip((keep * body.dt).tolist(), render(q[keep], conv, body.to), strict=True)
    ]
    return {"frames": frames, "frame": body.frame, "conventions": conv.echo()}


@operation(
    router,
    "/rigid-body",
    request=RigidBodyRequest,
    response=RigidBodyResponse,
    summary="Torque-free rigid body: orientation, angular velocity and momentum over time",
    description="Integrates Euler's equations of a free rigid body together with its "
    "orientation. `inertia` is three principal moments along the body axes, or a full "
    "symmetric positive-definite 3x3 tensor in body axes (diagonalised; the principal axes are "
    "returned). `omega` is the initial angular velocity in body (default) or world components; "
    "`rotation` the initial orientation (body -> world). Each of the `steps` + 1 frames gives "
    "the orientation, ω in body and world components, the angular momentum L = I ω in world "
    "components (conserved without torque, the document's closing remark) and the kinetic "
    "energy. The integrator is a fourth-order Lie–Poisson splitting (Yoshida's composition of "
    "the Strang splitting H = |L|²/2I₂ + (1/I₁ − 1/I₂) L₁²/2 + (1/I₃ − 1/I₂) L₃²/2, every part "
    "an exact rotation): |L| and world L are conserved to rounding, and the energy error is "
    "bounded, without drift, about 1e-8 relative at dt = 1 % of the rotation period; `drift` "
    "reports both.\n" + VECTORS_DOC,
    examples={
        "tennis-racket": {
            "summary": "Spin close to the intermediate axis: the body flips (tennis racket)",
            "value": {
                "inertia": [1, 2, 3],
                "omega": [0.001, 1, 0.001],
                "dt": 0.5,
                "steps": 4,
                "to": ["quaternion"],
            },
        },
        "tensor": {
            "summary": "A full inertia tensor and a world-frame angular velocity",
            "value": {
                "inertia": [[2, 0.1, 0], [0.1, 1.5, 0], [0, 0, 1]],
                "omega": [0, 0, 2],
                "omega_frame": "world",
                "dt": 0.01,
                "steps": 2,
                "to": ["axis_angle"],
            },
        },
    },
    # a sequential time loop: 100,000 steps take ~0.35 s before rendering
    offload=lambda b: b.steps > 1000,
)
def rigid_body(body: RigidBodyRequest, settings: Settings) -> dict[str, Any]:
    check_count(body.steps, settings.max_steps, ("body", "steps"), "steps")
    keep = _sampled(body.steps, body.every)
    check_count(len(keep) - 1, settings.max_frames, ("body", "every"), "frames after the first")
    conv = resolve(body)
    q0 = to_quaternion(body.rotation, ("body", "rotation"), conv, settings)
    inertia = np.asarray(body.inertia, dtype=np.float64)
    if conv.mirrored and inertia.shape == (3, 3):
        inertia = handedness.mirror_matrix(inertia)
    omega = _omega_in(body.omega, conv)
    try:
        result = dynamics.simulate(
            inertia, q0, omega, body.dt, body.steps, omega_frame=body.omega_frame
        )
    except RotationError as exc:
        raise _placed(exc, ("inertia", "omega", "dt")) from None
    L, E = result.momentum, result.energy
    drift = {
        "angular_momentum": float(np.max(safe_norm(L - L[0]))) / max(float(safe_norm(L[0])), TINY),
        "energy": float(np.max(np.abs(E - E[0]))) / max(float(E[0]), TINY),
    }
    frames = [
        {
            "t": t,
            "rotation": r,
            "omega_body": wb,
            "omega_world": ww,
            "angular_momentum": m,
            "energy": e,
        }
        for t, r, wb, ww, m, e in zip(
            result.time[keep].tolist(),
            render(result.rotation[keep], conv, body.to),
            (conv.angle_out(result.omega_body[keep]) + 0.0).tolist(),  # + 0.0: no -0.0
            (conv.angle_out(result.omega_world[keep]) + 0.0).tolist(),
            (conv.angle_out(L[keep]) + 0.0).tolist(),
            (E[keep] + 0.0).tolist(),
            strict=True,
        )
    ]
    return {
        "frames": frames,
        "principal_moments": result.moments,
        "principal_axes": result.axes + 0.0,
        "drift": drift,
        "conventions": conv.echo(),
    }
