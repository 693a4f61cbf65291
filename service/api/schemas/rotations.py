"""Requests and responses of /v1/convert, /v1/rotate, /v1/compose and /v1/relative."""

from __future__ import annotations

from typing import Annotated, Self

from pydantic import Field, model_validator
from typing_extensions import TypedDict

from .common import (
    IDENTITY,
    CompositionFrame,
    ConventionsIn,
    ConventionsOut,
    FastList,
    PointsIn,
    PointsOut,
    RotationIn,
    RotationOut,
    RotationRequest,
    _no_default,
    exactly_one,
    one_of,
)


class ConvertRequest(RotationRequest):
    """One rotation (``rotation``) or a batch (``rotations``). One model with two alternative
    fields rather than a union of two models: a union decided by a function would hand that
    function the whole body as Python objects (35 % of the time of a 5,000-rotation batch)."""

    model_config = one_of("rotation", "rotations")

    rotation: RotationIn = Field(
        default_factory=lambda: IDENTITY,
        description="One rotation; the answer has `rotation`. Give this or `rotations`.",
        json_schema_extra=_no_default,
    )
    rotations: FastList[RotationIn] = Field(
        default_factory=list,
        min_length=1,
        description="A batch; the answer has `rotations`, in the same order. Give this or "
        "`rotation`.",
    )

    @model_validator(mode="after")
    def _rotation_or_rotations(self) -> Self:
        exactly_one(self, "rotation", "rotations")
        return self


class RotateRequest(ConventionsIn):
    rotation: RotationIn
    points: PointsIn = Field(description="Points (x, y, z) in the input axes.")


class ComposeRequest(RotationRequest):
    rotations: FastList[RotationIn] = Field(min_length=1, description="In application order.")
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


class ConvertResponse(TypedDict):
    rotation: RotationOut
    conventions: ConventionsOut


class ConvertBatchResponse(TypedDict):
    rotations: list[RotationOut]
    conventions: ConventionsOut


class RotateResponse(TypedDict):
    points: Annotated[PointsOut, Field(description="Rotated points in the output axes.")]
    conventions: ConventionsOut


class ComposeResponse(TypedDict):
    rotation: RotationOut
    frame: CompositionFrame
    conventions: ConventionsOut


class RelativeResponse(TypedDict):
    rotation: RotationOut
    angle: Annotated[
        float, Field(description="Angle of the relative rotation, in [0, π] (or degrees).")
    ]
    frame: CompositionFrame
    conventions: ConventionsOut
