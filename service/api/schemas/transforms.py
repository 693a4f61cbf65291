"""Requests and responses of /v1/transform and /v1/transform/{decompose,apply,compose,inverse}."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field
from typing_extensions import TypedDict

from ...core import transform
from .common import (
    ConventionsIn,
    ConventionsOut,
    FastList,
    FiniteFloat,
    Floats3,
    Matrix4Out,
    PointsIn,
    PointsOut,
    RotationIn,
    RotationOut,
    RotationRequest,
    Strict,
    Vec3,
)

Vec4 = tuple[FiniteFloat, FiniteFloat, FiniteFloat, FiniteFloat]
Mat4 = tuple[Vec4, Vec4, Vec4, Vec4]

MATRIX_DOC = (
    "4x4 affine matrix in the request's `vectors` convention: in row convention "
    "(x' y' z' 1) = (x y z 1) M and the translation is the last row; in column convention the "
    "transpose. The last column (row convention) must be (0, 0, 0, 1)."
)


class TransformParts(Strict):
    """Scale, then rotate, then translate: M = MS MR MP in row convention."""

    scale: Vec3 = Field((1.0, 1.0, 1.0), description="(sx, sy, sz) along the model's own axes.")
    rotation: RotationIn = Field(description="Applied after the scale.")
    translation: Vec3 = Field(
        (0.0, 0.0, 0.0), description="(tx, ty, tz), applied last, in the input axes."
    )


class SrtIn(TransformParts):
    """A transform given by its parts: scale, then rotate, then translate."""

    type: Literal["srt"]


class MatrixTransformIn(Strict):
    """A transform given as a 4x4 matrix."""

    type: Literal["matrix"]
    matrix: Mat4 = Field(description=MATRIX_DOC)


TransformIn = Annotated[SrtIn | MatrixTransformIn, Field(discriminator="type")]


class TransformRequest(ConventionsIn, TransformParts):
    """The 4x4 matrix of a scale, a rotation and a translation."""


class DecomposeRequest(RotationRequest):
    matrix: Mat4 = Field(description=MATRIX_DOC)
    reflection: transform.Reflection = Field(
        "error",
        description="A matrix with a reflection (determinant < 0) does not say which axis is "
        "mirrored: 'error' (default) rejects it; 'negate_x' (or y, z) reports that axis's "
        "scale as negative, with the proper rotation that goes with it.",
    )


class ApplyRequest(ConventionsIn):
    transform: TransformIn
    points: PointsIn = Field(description="Points (x, y, z) in the input axes.")


class ComposeTransformsRequest(ConventionsIn):
    transforms: FastList[TransformIn] = Field(
        min_length=1, description="In application order: the first one is applied first."
    )


class InverseRequest(ConventionsIn):
    transform: TransformIn


# --- responses ----------------------------------------------------------------------------


class MatrixResponse(TypedDict):
    matrix: Annotated[
        Matrix4Out,
        Field(
            description="In the response's `vectors` convention (translation in the last row "
            "for row vectors, last column for column vectors) and output axes."
        ),
    ]
    conventions: ConventionsOut


class DecomposeResponse(TypedDict):
    scale: Annotated[
        Floats3,
        Field(description="Lengths of the matrix's axes; one is negative only for a reflection."),
    ]
    rotation: RotationOut
    translation: Floats3
    reflection: Annotated[bool, Field(description="The matrix had a reflection (det < 0).")]
    conventions: ConventionsOut


class ApplyResponse(TypedDict):
    points: Annotated[PointsOut, Field(description="Transformed points in the output axes.")]
    conventions: ConventionsOut
