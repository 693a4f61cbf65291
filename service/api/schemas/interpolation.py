"""Requests and responses of /v1/slerp and /v1/keyframes."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from .common import (
    WHOLE,
    CompositionFrame,
    ConventionsOut,
    FiniteFloat,
    RotationIn,
    RotationOut,
    RotationRequest,
    Strict,
    Vec3,
    _no_default,
)

SlerpPath = Literal["shortest", "direct"]
SlerpMethod = Literal["slerp", "nlerp", "cardan_lerp"]
KeyframeMethod = Literal["slerp", "nlerp", "spline", "cardan_lerp"]
Extrapolation = Literal["error", "clamp", "extrapolate"]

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


def _one_of(first: str, second: str) -> ConfigDict:
    """A request that needs exactly one of two fields, as the JSON schema says it."""
    return ConfigDict(json_schema_extra={"oneOf": [{"required": [first]}, {"required": [second]}]})


class SlerpRequest(RotationRequest):
    model_config = _one_of("frames", "times")

    start: RotationIn
    end: RotationIn
    frames: FrameCount = Field(
        2,
        description="Number of equally spaced frames, both ends included. Give this or `times`.",
        json_schema_extra=_no_default,
    )
    times: list[FiniteFloat] = Field(
        default_factory=list,
        min_length=1,
        description="Fractions to sample at (0 = start, 1 = end). Give this or `frames`.",
    )
    method: SlerpMethod = Field("slerp", description=METHODS_DOC)
    path: SlerpPath = Field(
        "shortest",
        description="'shortest': the shorter arc (at most half a turn). 'direct': keep the "
        "quaternions' signs as given, which may turn the long way round.",
    )
    extrapolation: Extrapolation = Field("error", description=EXTRAPOLATION_DOC)
    points: list[Vec3] = Field(
        default_factory=list,
        description="If given, every frame also carries these points rotated by its rotation.",
    )


class KeyIn(Strict):
    time: FiniteFloat
    rotation: RotationIn


class KeyframesRequest(RotationRequest):
    model_config = _one_of("times", "frame_rate")

    keys: list[KeyIn] = Field(min_length=2, description="At least two, strictly increasing times.")
    times: list[FiniteFloat] = Field(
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
    method: KeyframeMethod = Field(
        "slerp",
        description=METHODS_DOC + " 'spline': C2 cubic spline in rotation-vector space "
        "(scipy's RotationSpline): angular velocity and acceleration continuous at the keys.",
    )
    extrapolation: Extrapolation = Field("error", description=EXTRAPOLATION_DOC)
    angular_velocity_frame: CompositionFrame = Field(
        "world",
        description="Frame of the reported angular velocity: 'world' (fixed axes) or 'body' "
        "(the rotating body's own axes).",
    )


# --- responses ----------------------------------------------------------------------------


class SlerpFrame(BaseModel):
    t: float
    rotation: RotationOut
    angle: float = Field(
        description="Angle between `start` and this frame's rotation, in [0, π] (or degrees): "
        "it grows in equal steps for equal steps of t with slerp, not with cardan_lerp."
    )
    points: list[tuple[float, float, float]] | None = Field(
        None, description="The request's points rotated by this frame (if points were given)."
    )


class SlerpResponse(BaseModel):
    frames: list[SlerpFrame]
    method: SlerpMethod
    path: SlerpPath
    extrapolation: Extrapolation
    conventions: ConventionsOut


class KeyFrameOut(BaseModel):
    time: float
    rotation: RotationOut
    angular_velocity: tuple[float, float, float] = Field(
        description="In `angular_velocity_frame`, in the request's angle unit per unit of time."
    )


class KeyframesResponse(BaseModel):
    frames: list[KeyFrameOut]
    method: KeyframeMethod
    extrapolation: Extrapolation
    angular_velocity_frame: CompositionFrame
    conventions: ConventionsOut
