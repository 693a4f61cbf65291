"""Requests and responses of /v1/slerp and /v1/keyframes."""

from __future__ import annotations

from typing import Annotated, Literal, NotRequired, Self

import numpy as np
from pydantic import Field, model_validator
from typing_extensions import TypedDict

from ...core import interpolation
from .common import (
    WHOLE,
    CompositionFrame,
    ConventionsOut,
    FastList,
    FiniteFloat,
    Floats3,
    PointsIn,
    PointsOut,
    RotationIn,
    RotationOut,
    RotationRequest,
    Strict,
    _no_default,
    exactly_one,
    one_of,
)

SlerpPath = Literal["shortest", "direct"]

METHODS_DOC = (
    "'slerp': constant angular rate about one axis, equal steps in time give equal angles. "
    "'nlerp': normalised linear interpolation of the quaternions, the same path at an uneven "
    "rate. 'cardan_lerp': the Cardan angles interpolated linearly, for comparison only: uneven "
    "angles and not the shortest path."
)


FrameCount = Annotated[int, Field(ge=2), WHOLE]

EXTRAPOLATION_DOC = (
    "For times outside the keys: 'error' (default) rejects them; 'clamp' holds the end key; "
    "'extrapolate' keeps turning at the end key's angular velocity."
)


class SlerpRequest(RotationRequest):
    model_config = one_of("frames", "times")

    start: RotationIn
    end: RotationIn
    frames: FrameCount = Field(
        2,
        description="Number of equally spaced frames, both ends included. Give this or `times`.",
        json_schema_extra=_no_default,
    )
    times: FastList[FiniteFloat] = Field(
        default_factory=list,
        min_length=1,
        description="Fractions to sample at (0 = start, 1 = end). Give this or `frames`.",
    )
    method: interpolation.SlerpMethod = Field("slerp", description=METHODS_DOC)
    path: SlerpPath = Field(
        "shortest",
        description="'shortest': the shorter arc (at most half a turn). 'direct': keep the "
        "quaternions' signs as given, which may turn the long way round.",
    )
    extrapolation: interpolation.Extrapolation = Field("error", description=EXTRAPOLATION_DOC)
    points: PointsIn = Field(
        default_factory=lambda: np.empty((0, 3)),
        description="If given, every frame also carries these points rotated by its rotation.",
    )

    @model_validator(mode="after")
    def _frames_or_times(self) -> Self:
        exactly_one(self, "frames", "times")
        return self


class KeyIn(Strict):
    time: FiniteFloat
    rotation: RotationIn


class KeyframesRequest(RotationRequest):
    model_config = one_of("times", "frame_rate")

    keys: FastList[KeyIn] = Field(
        min_length=2, description="At least two, strictly increasing times."
    )
    times: FastList[FiniteFloat] = Field(
        default_factory=list,
        min_length=1,
        description="Times to sample at, in the keys' time unit. Give this or `frame_rate`.",
    )
    frame_rate: FiniteFloat = Field(
        30.0,
        gt=0,
        description="Frames per unit of time, from the first key's time up to the last key's. "
        "Give this or `times`.",
        json_schema_extra=_no_default,
    )
    method: interpolation.Method = Field(
        "slerp",
        description=METHODS_DOC + " 'spline': C2 cubic spline in rotation-vector space "
        "(scipy's RotationSpline): angular velocity and acceleration continuous at the keys.",
    )
    extrapolation: interpolation.Extrapolation = Field("error", description=EXTRAPOLATION_DOC)
    angular_velocity_frame: CompositionFrame = Field(
        "world",
        description="Frame of the reported angular velocity (and, for the spline, angular "
        "acceleration): 'world' (fixed axes) or 'body' (the rotating body's own axes).",
    )
    points: PointsIn = Field(
        default_factory=lambda: np.empty((0, 3)),
        description="If given, every frame also carries these points rotated by its rotation.",
    )

    @model_validator(mode="after")
    def _times_or_rate(self) -> Self:
        exactly_one(self, "times", "frame_rate")
        return self


# --- responses ----------------------------------------------------------------------------


class SlerpFrame(TypedDict):
    t: float
    rotation: RotationOut
    angle: Annotated[
        float,
        Field(
            description="Angle between `start` and this frame's rotation, in [0, π] (or "
            "degrees): it grows in equal steps for equal steps of t with slerp, not with "
            "cardan_lerp."
        ),
    ]
    points: NotRequired[
        Annotated[
            PointsOut,
            Field(description="The request's points rotated by this frame (if points were given)."),
        ]
    ]


class SlerpResponse(TypedDict):
    frames: list[SlerpFrame]
    method: interpolation.SlerpMethod
    path: SlerpPath
    extrapolation: interpolation.Extrapolation
    conventions: ConventionsOut


class KeyFrameOut(TypedDict):
    time: float
    rotation: RotationOut
    angular_velocity: Annotated[
        Floats3,
        Field(
            description="In `angular_velocity_frame`, in the request's angle unit per unit of time."
        ),
    ]
    angular_acceleration: NotRequired[
        Annotated[
            Floats3,
            Field(
                description="The spline only: dω/dt in `angular_velocity_frame`, in the angle "
                "unit per unit of time squared (0 outside the keys with clamp or extrapolate)."
            ),
        ]
    ]
    points: NotRequired[
        Annotated[
            PointsOut,
            Field(description="The request's points rotated by this frame (if points were given)."),
        ]
    ]


class KeyframesResponse(TypedDict):
    frames: list[KeyFrameOut]
    method: interpolation.Method
    extrapolation: interpolation.Extrapolation
    angular_velocity_frame: CompositionFrame
    conventions: ConventionsOut
