"""Requests and responses of /v1/trajectory, /v1/motion, /v1/integrate and /v1/rigid-body."""

from __future__ import annotations

from typing import Annotated, Any, Literal, NotRequired

from pydantic import Discriminator, Field, PlainValidator, Tag, WithJsonSchema
from typing_extensions import TypedDict

from ...core import Array, motion
from .common import (
    IDENTITY,
    WHOLE,
    CompositionFrame,
    ConventionsIn,
    ConventionsOut,
    DavenportOutput,
    FastList,
    FiniteFloat,
    Floats3,
    Mat3,
    Matrix4Out,
    OutputForm,
    PointsIn,
    RotationIn,
    RotationOut,
    RotationRequest,
    Strict,
    Vec3,
    _array,
    numbers,
)

PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
Count = Annotated[int, Field(ge=0), WHOLE]
Every = Annotated[
    int,
    Field(
        ge=1,
        description="Return every n-th frame (default 1: all); the last one is always included. "
        "The integration itself still takes every step.",
    ),
    WHOLE,
]


# --- requests ---------------------------------------------------------------------------------


class TrajectoryStep(Strict):
    rotation: RotationIn = Field(description="The rotation applied at every repetition.")
    repeat: Count = Field(description="How many times it is applied (one frame after each).")
    frame: CompositionFrame = Field(
        "world",
        description="'world': each application turns about the fixed axes (after what came "
        "before). 'body': about the points' own axes as the previous turns left them.",
    )


class TrajectoryRequest(ConventionsIn, DavenportOutput):
    points: PointsIn = Field(description="Points (x, y, z) in the input axes.")
    steps: FastList[TrajectoryStep] = Field(min_length=1, description="Applied in order.")
    method: motion.Method = Field(
        "quaternion",
        description="'quaternion': v' = q v q̄ (the document's source code 1); 'matrix': "
        "v' = v M with the arbitrary-axis matrix (source code 2). Both give the same frames.",
    )
    to: FastList[OutputForm] = Field(
        default_factory=list,
        description="Also return the accumulated rotation of every frame in these forms "
        "(default: none).",
    )


class MotionRequest(RotationRequest):
    position: Vec3 = Field((0.0, 0.0, 0.0), description="Initial position.")
    rotation: RotationIn = Field(
        default_factory=lambda: IDENTITY, description="Initial rotation (default identity)."
    )
    forward: Vec3 = Field(
        (0.0, 0.0, -1.0),
        description="The model's forward axis in its own axes (default -Z, as in the DX "
        "Library samples); any non-zero length.",
    )
    speed: FiniteFloat = Field(description="Distance moved along forward each frame.")
    turn: RotationIn = Field(
        description="Turn applied each frame, e.g. Cardan (0, r, 0) for sample 1 or an "
        "axis-angle for sample 2."
    )
    frame: CompositionFrame = Field(
        "world",
        description="'world': the turn is about the fixed axes (sample 2's M = M * RotAxis); "
        "'body': about the model's own axes.",
    )
    steps: Count = Field(description="Frames to advance; the answer has steps + 1 frames.")


class Segment(Strict):
    omega: Vec3 = Field(description="Angular velocity, in the request's unit per unit time.")
    steps: Count = Field(description="Steps of dt spent at this angular velocity.")


class IntegrateBase(RotationRequest):
    rotation: RotationIn = Field(
        default_factory=lambda: IDENTITY, description="Orientation at t = 0 (default identity)."
    )
    dt: PositiveFloat = Field(description="Time step (any time unit, > 0).")
    frame: CompositionFrame = Field(
        "world",
        description="'world': omega is in world axes (q' = exp(ω dt) q); 'body': in the body's "
        "own axes (q' = q exp(ω dt)).",
    )
    every: Every = 1


class IntegrateRequest(IntegrateBase):
    omega: Vec3 = Field(description="Constant angular velocity, in the request's unit per time.")
    steps: Count = Field(description="Number of steps; the answer has steps + 1 frames.")


class IntegrateSegmentsRequest(IntegrateBase):
    segments: FastList[Segment] = Field(
        min_length=1, description="Piecewise-constant angular velocity, in order."
    )


def _integrate_shape(value: Any) -> str:
    return "piecewise" if isinstance(value, dict) and "segments" in value else "constant"


IntegrateBody = Annotated[
    Annotated[IntegrateRequest, Tag("constant")]
    | Annotated[IntegrateSegmentsRequest, Tag("piecewise")],
    Discriminator(_integrate_shape),
]


Moments = tuple[PositiveFloat, PositiveFloat, PositiveFloat]


def _inertia_shape(value: Any) -> str:
    nested = isinstance(value, list) and bool(value) and isinstance(value[0], list)
    return "tensor" if nested else "moments"


Inertia = Annotated[
    Annotated[Moments, Tag("moments")] | Annotated[Mat3, Tag("tensor")],
    Discriminator(_inertia_shape),
]


class RigidBodyRequest(RotationRequest):
    inertia: Inertia = Field(
        description="Principal moments [I1, I2, I3] along the body axes, or the full 3x3 "
        "inertia tensor in body axes (symmetric positive definite; it is diagonalised)."
    )
    rotation: RotationIn = Field(
        default_factory=lambda: IDENTITY,
        description="Initial orientation, body -> world (default identity).",
    )
    omega: Vec3 = Field(description="Initial angular velocity, in the request's unit per time.")
    omega_frame: Literal["body", "world"] = Field(
        "body", description="Whether omega is given in body or world components."
    )
    dt: PositiveFloat = Field(description="Time step (any time unit, > 0).")
    steps: Count = Field(description="Number of steps; the answer has steps + 1 frames.")
    every: Every = 1


# --- responses --------------------------------------------------------------------------------

#: (frames, points, 3), encoded as nested lists
FramesOut = Annotated[
    Array,
    PlainValidator(_array),
    WithJsonSchema({"type": "array", "items": {"type": "array", "items": numbers(3)}}),
]


class TrajectoryResponse(TypedDict):
    frames: Annotated[
        FramesOut,
        Field(
            description="1 + sum(repeat) frames: the input points, then the points after every "
            "single application, in the output axes."
        ),
    ]
    rotations: NotRequired[
        Annotated[
            list[RotationOut],
            Field(description="The accumulated rotation of each frame (only when `to` is given)."),
        ]
    ]
    method: motion.Method
    step_frames: Annotated[
        list[CompositionFrame], Field(description="The frame each step turned about.")
    ]
    conventions: ConventionsOut


class MotionFrame(TypedDict):
    position: Floats3
    rotation: RotationOut
    matrix: Annotated[
        Matrix4Out,
        Field(
            description="Model matrix M = MR MP: translation in the last row in row convention "
            "(m[3][0..2], as the DX Library), in the last column in column convention."
        ),
    ]


class MotionResponse(TypedDict):
    frames: Annotated[
        list[MotionFrame], Field(description="steps + 1 frames; frame 0 is the initial pose.")
    ]
    frame: CompositionFrame
    conventions: ConventionsOut


class OrientationFrame(TypedDict):
    t: float
    rotation: RotationOut


class IntegrateResponse(TypedDict):
    frames: Annotated[list[OrientationFrame], Field(description="At t = 0, dt, 2 dt, ...")]
    frame: CompositionFrame
    conventions: ConventionsOut


class RigidBodyFrame(TypedDict):
    t: float
    rotation: Annotated[RotationOut, Field(description="Orientation, body -> world.")]
    omega_body: Annotated[Floats3, Field(description="Angular velocity in body components.")]
    omega_world: Annotated[Floats3, Field(description="Angular velocity in world components.")]
    angular_momentum: Annotated[
        Floats3,
        Field(
            description="L = I ω in world components (conserved), inertia units x the "
            "request's angle unit per time."
        ),
    ]
    energy: Annotated[
        float, Field(description="Kinetic energy ½ ω·Iω, with ω in radians per time.")
    ]


class Drift(TypedDict):
    angular_momentum: Annotated[
        float, Field(description="max |L(t) − L(0)| / |L(0)| over all steps.")
    ]
    energy: Annotated[float, Field(description="max |E(t) − E(0)| / E(0) over all steps.")]


class RigidBodyResponse(TypedDict):
    frames: list[RigidBodyFrame]
    principal_moments: Annotated[
        Floats3,
        Field(description="The moments as given, or the eigenvalues of the tensor (ascending)."),
    ]
    principal_axes: Annotated[
        list[Floats3],
        Field(
            min_length=3,
            max_length=3,
            description="Unit principal axes (rows, matching principal_moments) in body "
            "components.",
        ),
    ]
    drift: Annotated[
        Drift, Field(description="How well the integrator kept the conserved quantities.")
    ]
    conventions: ConventionsOut
