"""Requests and responses of /v1/convert, /v1/rotate, /v1/compose and /v1/relative."""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, Discriminator, Field, Tag

from .common import (
    CompositionFrame,
    ConventionsIn,
    ConventionsOut,
    RotationIn,
    RotationOut,
    RotationRequest,
    Vec3,
)


class ConvertRequest(RotationRequest):
    rotation: RotationIn


class ConvertBatchRequest(RotationRequest):
    rotations: list[RotationIn] = Field(min_length=1)


def _convert_shape(value: Any) -> str:
    return "batch" if isinstance(value, dict) and "rotations" in value else "single"


ConvertBody = Annotated[
    Annotated[ConvertRequest, Tag("single")] | Annotated[ConvertBatchRequest, Tag("batch")],
    Discriminator(_convert_shape),
]


class RotateRequest(ConventionsIn):
    rotation: RotationIn
    points: list[Vec3] = Field(description="Points (x, y, z) in the input handedness.")


class ComposeRequest(RotationRequest):
    rotations: list[RotationIn] = Field(min_length=1, description="In application order.")
    frame: CompositionFrame = Field(
        "world",
        description="'world': each rotation turns about the fixed axes (r1 first, then r2 about "
        "the world axes: q = q2 q1). 'body': each turns about the axes as moved by the ones "
        "before it (q = q1 q2).",
    )


class RelativeRequest(RotationRequest):
    start: RotationIn
    end: RotationIn
    frame: CompositionFrame = Field(
        "world",
        description="'world': end = start, then the result about the world axes. 'body': the "
        "result is expressed in start's own axes (end = result, then start).",
    )


# --- responses ----------------------------------------------------------------------------


class ConvertResponse(BaseModel):
    rotation: RotationOut
    conventions: ConventionsOut


class ConvertBatchResponse(BaseModel):
    rotations: list[RotationOut]
    conventions: ConventionsOut


class RotateResponse(BaseModel):
    points: list[tuple[float, float, float]] = Field(
        description="Rotated points in the output handedness."
    )
    conventions: ConventionsOut


class ComposeResponse(BaseModel):
    rotation: RotationOut
    frame: CompositionFrame
    conventions: ConventionsOut


class RelativeResponse(BaseModel):
    rotation: RotationOut
    angle: float = Field(description="Angle of the relative rotation, in [0, π] (or degrees).")
    frame: CompositionFrame
    conventions: ConventionsOut
