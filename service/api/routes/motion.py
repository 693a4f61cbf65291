"""Step programs, motion samples, angular-velocity integration and the torque-free rigid body."""

from __future__ import annotations

from typing import Annotated, Any

import numpy as np
from fastapi import APIRouter, Body

from ...core import Array, axis_angle, motion, rigid_body
from ..conventions import CONVENTIONS_DOC, resolve
from ..errors import check_count
from ..openapi import PROBLEMS
from ..routing import AppSettings, OperationRoute, serving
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
from ..svg import POINT_PATHS

router = APIRouter(prefix="/v1", tags=["motion"], route_class=OperationRoute)

VECTORS_DOC = (
    CONVENTIONS_DOC
    + """
**Axes.** Positions, directions (`forward`) and points are read in `axes` and written in
`output_axes` like points, P v (left to right handedness: (x, y, z) -> (x, y, -z)). Angular
velocity and angular momentum, in world or body components, are axial vectors and map like
rotation vectors, det(P) P ω ((x, y, z) -> (-x, -y, z) for the z mirror); an inertia tensor
becomes P I Pᵀ, principal moments are permuted with the axes (their values unchanged) and
principal axes are directions in the output axes; 4x4 model matrices map as
diag(P, 1) M diag(Pᵀ, 1); times and energies do not change. Angular velocities are in the
request's `unit` per unit time (the output unit in the response).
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


TRAJECTORY_EXAMPLES = {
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
}


@router.post(
    "/trajectory",
    summary="Points after every single application of repeated rotations",
    description="The design document's worked example (source code 1 and 2, figure 1): each "
    "step applies its `rotation` `repeat` times and a frame is recorded after every single "
    "application, so there are 1 + sum(repeat) frames, frame 0 being the input points. A step "
    "turns about the fixed world axes (`frame: world`, default: v' = v M_sofar M_step) or about "
    "the points' own axes as the earlier turns left them (`frame: body`). `method` follows "
    "either of the document's programs, q v q̄ (`quaternion`) or v M with the arbitrary-axis "
    "matrix (`matrix`); they agree to rounding. Applying a rotation j times is computed as one "
    "rotation by j times its angle, so no error accumulates along the frames.\n" + VECTORS_DOC,
    responses=PROBLEMS,
)
@serving(
    # 1,000,000 frame points at the limits take about 0.45 s to encode
    offload=lambda b: sum(s.repeat for s in b.steps) * max(1, len(b.points)) > 20_000,
    renderings=(POINT_PATHS,),
)
def trajectory(
    body: Annotated[TrajectoryRequest, Body(openapi_examples=TRAJECTORY_EXAMPLES)],
    settings: AppSettings,
) -> TrajectoryResponse:
    conv = resolve(body)
    check_count(len(body.steps), settings.max_rotations, ("body", "steps"), "steps")
    count = 1 + sum(step.repeat for step in body.steps)
    check_count(count, settings.max_frames, ("body", "steps"), "frames")
    check_count(
        count * len(body.points), settings.max_frame_points, ("body", "points"), "frame points"
    )
    locs = [("body", "steps", i, "rotation") for i in range(len(body.steps))]
    q = conv.rotations([s.rotation for s in body.steps], locs, settings)
    rotvecs = axis_angle.quaternion_to_rotvec(q)
    repeats = [s.repeat for s in body.steps]
    in_body = [s.frame == "body" for s in body.steps]
    points = conv.points(body.points)
    frames = motion.trajectory(points, rotvecs, repeats, in_body, method=body.method)
    result: TrajectoryResponse = {
        "frames": conv.points_out(frames),
        "method": body.method,
        "step_frames": [s.frame for s in body.steps],
        "conventions": conv.echo(),
    }
    if body.to:
        result["rotations"] = conv.render(motion.program(rotvecs, repeats, in_body), body.to)
    return result


MOTION_EXAMPLES = {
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
}


@router.post(
    "/motion",
    name="motion",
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
    responses=PROBLEMS,
)
@serving(offload=lambda b: b.steps > 1000)  # 10,000 frames of all forms: about 0.35 s
def drive_model(
    body: Annotated[MotionRequest, Body(openapi_examples=MOTION_EXAMPLES)], settings: AppSettings
) -> MotionResponse:
    check_count(body.steps + 1, settings.max_frames, ("body", "steps"), "frames")
    conv = resolve(body)
    locs = [("body", "rotation"), ("body", "turn")]
    q = conv.rotations([body.rotation, body.turn], locs, settings)
    position, forward = conv.points([body.position, body.forward])
    turn = axis_angle.quaternion_to_rotvec(q[1])
    positions, rotations = motion.drive(
        position, q[0], forward, body.speed, turn, body.steps, body.frame
    )
    M = motion.model_matrix(rotations, positions, vectors=conv.output_vectors)
    frames = zip(
        conv.points_out(positions).tolist(),
        conv.render(rotations, body.to),
        conv.points_out(M).tolist(),
        strict=True,
    )
    return {
        "frames": [{"position": p, "rotation": r, "matrix": m} for p, r, m in frames],
        "frame": body.frame,
        "conventions": conv.echo(),
    }


def _sampled(steps: int, every: int) -> Array:
    """Indices of the frames to return: every n-th one and always the last."""
    kept: Array = np.unique(np.append(np.arange(0, steps + 1, min(every, steps + 1)), steps))
    return kept


INTEGRATE_EXAMPLES = {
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
}  # fmt: skip


def _integrate_steps(body: Any) -> int:
    return sum(s.steps for s in getattr(body, "segments", [body]))


@router.post(
    "/integrate",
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
    responses=PROBLEMS,
)
@serving(offload=lambda b: _integrate_steps(b) > 1000)  # 100,000 frames of all forms: ~3 s
def integrate(
    body: Annotated[IntegrateBody, Body(openapi_examples=INTEGRATE_EXAMPLES)],
    settings: AppSettings,
) -> IntegrateResponse:
    if isinstance(body, IntegrateRequest):
        omega, steps, loc = [body.omega], [body.steps], ("body", "steps")
    else:
        omega, steps = [s.omega for s in body.segments], [s.steps for s in body.segments]
        loc = ("body", "segments")
    check_count(sum(steps), settings.max_steps, loc, "steps")
    keep = _sampled(sum(steps), body.every)
    check_count(len(keep) - 1, settings.max_frames, ("body", "every"), "frames after the first")
    conv = resolve(body)
    q0 = conv.rotation(body.rotation, ("body", "rotation"), settings)
    q = motion.integrate(q0, conv.axial(omega), steps, body.dt, body.frame)
    times = conv.points_out(keep * body.dt).tolist()
    return {
        "frames": [
            {"t": t, "rotation": r}
            for t, r in zip(times, conv.render(q[keep], body.to), strict=True)
        ],
        "frame": body.frame,
        "conventions": conv.echo(),
    }


RIGID_BODY_EXAMPLES = {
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
}


@router.post(
    "/rigid-body",
    name="rigid_body",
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
    responses=PROBLEMS,
)
@serving(offload=lambda b: b.steps > 1000)  # a sequential loop: 100,000 steps take ~0.35 s
def simulate_rigid_body(
    body: Annotated[RigidBodyRequest, Body(openapi_examples=RIGID_BODY_EXAMPLES)],
    settings: AppSettings,
) -> RigidBodyResponse:
    check_count(body.steps, settings.max_steps, ("body", "steps"), "steps")
    keep = _sampled(body.steps, body.every)
    check_count(len(keep) - 1, settings.max_frames, ("body", "every"), "frames after the first")
    conv = resolve(body)
    q0 = conv.rotation(body.rotation, ("body", "rotation"), settings)
    result = rigid_body.simulate(
        conv.tensor(body.inertia), q0, conv.axial(body.omega), body.dt, body.steps,
        omega_frame=body.omega_frame,
    )  # fmt: skip
    drift = conv.points_out(np.array(result.drift())).tolist()
    frames = zip(
        conv.points_out(result.time[keep]).tolist(),
        conv.render(result.rotation[keep], body.to),
        conv.angles_out(result.omega_body[keep]).tolist(),
        conv.angles_out(result.omega_world[keep]).tolist(),
        conv.angles_out(result.momentum[keep]).tolist(),
        conv.points_out(result.energy[keep]).tolist(),
        strict=True,
    )
    return {
        "frames": [
            {
                "t": t,
                "rotation": r,
                "omega_body": wb,
                "omega_world": ww,
                "angular_momentum": m,
                "energy": e,
            }
            for t, r, wb, ww, m, e in frames
        ],
        "principal_moments": conv.points_out(result.moments).tolist(),
        "principal_axes": conv.points_out(result.axes).tolist(),
        "drift": {"angular_momentum": drift[0], "energy": drift[1]},
        "conventions": conv.echo(),
    }
