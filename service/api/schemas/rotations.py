"""Requests and responses of /v1/convert, /v1/inverse, /v1/rotate, /v1/compose and
/v1/relative."""

from __future__ import annotations

from typing import Annotated, Self

from pydantic import ConfigDict, Field, ValidationError, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError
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


class InverseRotationRequest(RotationRequest):
    """One rotation or a batch, as for /v1/convert."""

    model_config = one_of("rotation", "rotations")

    rotation: RotationIn = Field(
        default_factory=lambda: IDENTITY,
        description="One rotation; the answer has its inverse as `rotation`. Give this or "
        "`rotations`.",
        json_schema_extra=_no_default,
    )
    rotations: FastList[RotationIn] = Field(
        default_factory=list,
        min_length=1,
        description="A batch; the answer has their inverses as `rotations`, in the same order. "
        "Give this or `rotation`.",
    )

    @model_validator(mode="after")
    def _rotation_or_rotations(self) -> Self:
        exactly_one(self, "rotation", "rotations")
        return self


class RotateRequest(ConventionsIn):
    model_config = one_of("rotation", "rotations")

    rotation: RotationIn = Field(
        default_factory=lambda: IDENTITY,
        description="One rotation, applied to every point. Give this or `rotations`.",
        json_schema_extra=_no_default,
    )
    rotations: FastList[RotationIn] = Field(
        default_factory=list,
        min_length=1,
        description="Rotations paired with the points: point i turned by rotation i (as many "
        "points as rotations), or every rotation applied to the one point given. Give this or "
        "`rotation`.",
    )
    points: PointsIn = Field(description="Points (x, y, z) in the input axes.")

    @model_validator(mode="after")
    def _rotation_or_rotations(self) -> Self:
        exactly_one(self, "rotation", "rotations")
        return self


Batch = Annotated[FastList[RotationIn], Field(min_length=1)]


class ComposeRequest(RotationRequest):
    model_config = one_of("rotations", "batches")

    rotations: FastList[RotationIn] = Field(
        default_factory=list,
        min_length=1,
        description="In application order; the answer is their product as `rotation`. Give "
        "this or `batches`.",
    )
    batches: FastList[Batch] = Field(
        default_factory=list,
        min_length=1,
        description="Lists of N rotations each (or of one, which stands for N copies of it): "
        "the answer's `rotations` has N items, item i composed of the i-th of every list in "
        "list order (the first list applied first). Give this or `rotations`.",
    )
    frame: CompositionFrame = Field(
        "world",
        description="'world': each rotation turns about the fixed axes (r1 first, then r2 about "
        "the world axes: q = q2 q1). 'body': each turns about the axes as moved by the ones "
        "before it (q = q1 q2).",
    )

    @model_validator(mode="after")
    def _rotations_or_batches(self) -> Self:
        exactly_one(self, "rotations", "batches")
        return self


class RelativeRequest(RotationRequest):
    # One pair or the other, complete, and nothing of the other one.
    model_config = ConfigDict(
        json_schema_extra={
            "oneOf": [{"required": ["start", "end"]}, {"required": ["starts", "ends"]}],
            "dependentRequired": {
                "start": ["end"], "end": ["start"], "starts": ["ends"], "ends": ["starts"]
            },
        }
    )  # fmt: skip

    start: RotationIn = Field(
        default_factory=lambda: IDENTITY,
        description="With `end`: the answer's `rotation` carries start to end. Give these or "
        "`starts` and `ends`.",
        json_schema_extra=_no_default,
    )
    end: RotationIn = Field(default_factory=lambda: IDENTITY, json_schema_extra=_no_default)
    starts: FastList[RotationIn] = Field(
        default_factory=list,
        min_length=1,
        description="With `ends` (as many): the answer's `rotations` and `angles`, item i "
        "carrying starts[i] to ends[i]. Give these or `start` and `end`.",
    )
    ends: FastList[RotationIn] = Field(default_factory=list, min_length=1)
    frame: CompositionFrame = Field(
        "world",
        description="'world': end = start, then the result about the world axes. 'body': the "
        "result is expressed in start's own axes (end = result, then start).",
    )

    @model_validator(mode="after")
    def _one_pair(self) -> Self:
        given = self.model_fields_set
        batch = [name for name in ("starts", "ends") if name in given]
        if batch and ("start" in given or "end" in given):
            error = PydanticCustomError("one_of", "give `start` and `end`, or `starts` and `ends`")
            detail = InitErrorDetails(type=error, loc=(batch[0],), input=getattr(self, batch[0]))
            raise ValidationError.from_exception_data(type(self).__name__, [detail])
        missing = [name for name in (("starts", "ends") if batch else ("start", "end"))
                   if name not in given]  # fmt: skip
        if missing:
            detail = InitErrorDetails(type="missing", loc=(missing[0],), input={})
            raise ValidationError.from_exception_data(type(self).__name__, [detail])
        return self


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


class ComposeBatchResponse(TypedDict):
    rotations: Annotated[
        list[RotationOut], Field(description="Item i composed of the i-th rotation of every list.")
    ]
    frame: CompositionFrame
    conventions: ConventionsOut


class RelativeResponse(TypedDict):
    rotation: RotationOut
    angle: Annotated[
        float, Field(description="Angle of the relative rotation, in [0, π] (or degrees).")
    ]
    frame: CompositionFrame
    conventions: ConventionsOut


class RelativeBatchResponse(TypedDict):
    rotations: Annotated[
        list[RotationOut], Field(description="Item i carries starts[i] to ends[i].")
    ]
    angles: Annotated[list[float], Field(description="Their angles, each in [0, π] (or degrees).")]
    frame: CompositionFrame
    conventions: ConventionsOut
