"""4x4 transforms: compose from parts, decompose, apply to points, chain, invert."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body

from ...core import transform
from ..conventions import CONVENTIONS_DOC, resolve
from ..errors import check_count, sources
from ..openapi import PROBLEMS
from ..routing import AppSettings, Binary, OperationRoute, binary_example, serving
from ..schemas.transforms import (
    ApplyRequest,
    ApplyResponse,
    ComposeTransformsRequest,
    DecomposeRequest,
    DecomposeResponse,
    InverseRequest,
    MatrixResponse,
    MatrixTransformIn,
    SrtIn,
    TransformRequest,
)

router = APIRouter(prefix="/v1", tags=["transforms"], route_class=OperationRoute)

TRANSFORM_DOC = (
    CONVENTIONS_DOC
    + """
**4x4 layout.** Row convention (the default): (x' y' z' 1) = (x y z 1) M with M = MS MR MP
(scale, then rotate, then translate) and the translation in the last row, m[3][0..2], as the DX
Library's MATRIX. Column convention: the transpose, translation in the last column. An input
matrix must be affine: its last column (row convention) must be (0, 0, 0, 1) within the
server's matrix tolerance; projective matrices are rejected with `not-affine`. A transform given
by parts is `{"type": "srt", "scale", "rotation", "translation"}`, one given as a matrix
`{"type": "matrix", "matrix"}`.

**Axes.** A 4x4 transform given in `axes` comes out in `output_axes` as
diag(P, 1) M diag(Pᵀ, 1) (either vector convention): its translation moves as a point (P t), its
rotation as P R Pᵀ, and scale factors along the model's axes are permuted with them
(P diag(s) Pᵀ, no sign change); a decomposition reports scale, rotation and translation in
`output_axes`.
"""
)

SRT = {
    "type": "srt",
    "scale": [2, 2, 2],
    "rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90},
    "translation": [10, 0, 0],
}
PARTS = {k: v for k, v in SRT.items() if k != "type"}

TRANSFORM_EXAMPLES = {
    "scale-rotate-translate": {
        "summary": "Double the size, turn 90° about Z, move 10 along X",
        "value": {"unit": "deg", **PARTS},
    },
    "opengl-column": {
        "summary": "The same in OpenGL's column convention, right-handed",
        "value": {"preset": "opengl", "unit": "deg", **PARTS},
    },
}


@router.post(
    "/transform",
    summary="4x4 matrix of a scale, a rotation and a translation",
    description="M = MS MR MP in row convention: scale by `scale` (default (1, 1, 1)) along "
    "the model's axes, then rotate by `rotation`, then translate by `translation` (default "
    "(0, 0, 0)); the translation is the last row. In column convention the transpose.\n"
    + TRANSFORM_DOC,
    responses=PROBLEMS,
)
def compose_transform(
    body: Annotated[TransformRequest, Body(openapi_examples=TRANSFORM_EXAMPLES)],
    settings: AppSettings,
) -> MatrixResponse:
    conv = resolve(body)
    srt = SrtIn(type="srt", scale=body.scale, rotation=body.rotation, translation=body.translation)
    C = conv.transforms([srt], [("body",)], settings)[0]
    return {"matrix": conv.matrix4_out(C), "conventions": conv.echo()}


DECOMPOSE_EXAMPLES = {
    "scaled-rotated-moved": {
        "summary": "Back from the matrix of /v1/transform's first example",
        "value": {
            "unit": "deg",
            "to": ["axis_angle"],
            "matrix": [[0, 2, 0, 0], [-2, 0, 0, 0], [0, 0, 2, 0], [10, 0, 0, 1]],
        },
    },
    "mirrored": {
        "summary": "A mirrored model (scale -1 along X), made explicit",
        "value": {
            "reflection": "negate_x",
            "to": ["quaternion"],
            "matrix": [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 5, 1]],
        },
    },
}


@router.post(
    "/transform/decompose",
    summary="Split a 4x4 matrix into scale, rotation and translation",
    description="The inverse of `/v1/transform`: the scale factors are the lengths of the "
    "matrix's axes (rows in row convention), the rotation comes out in the forms listed in "
    "`to`, the translation is the last row. Never a wrong rotation: a matrix with shear "
    "(axes not perpendicular) is rejected (`shear`), a singular one (a zero scale) too "
    "(`singular-matrix`); a reflection (determinant < 0) is rejected (`reflection`) unless "
    '`"reflection": "negate_x"` (or y, z) says which scale factor carries the minus sign.\n'
    + TRANSFORM_DOC,
    responses=PROBLEMS,
)
def decompose_transform(
    body: Annotated[DecomposeRequest, Body(openapi_examples=DECOMPOSE_EXAMPLES)],
    settings: AppSettings,
) -> DecomposeResponse:
    conv = resolve(body)
    C = conv.matrix4(body.matrix, settings)
    tolerance = settings.matrix_tolerance
    scale, q, translation = transform.to_parts(
        C, vectors="column", tolerance=tolerance, reflection=body.reflection
    )
    return {
        "scale": conv.points_out(scale).tolist(),
        "rotation": conv.render_one(q, body.to),
        "translation": conv.points_out(translation).tolist(),
        "reflection": bool((scale < 0).any()),  # only a reflection makes a scale negative
        "conventions": conv.echo(),
    }


POINTS = Binary(
    result=lambda payload: payload["points"],
    example=binary_example(
        "/v1/transform/apply",
        '{"transform": {"type": "srt", "scale": [2, 2, 2], "translation": [10, 0, 0]}}',
    ),
)
APPLY_EXAMPLES = {
    "parts": {
        "summary": "Scale 2, turn 90° about Z, move 10 along X",
        "value": {"unit": "deg", "transform": SRT, "points": [[1, 0, 0], [0, 1, 0]]},
    },
    "matrix": {
        "summary": "The same transform as a row-convention matrix",
        "value": {
            "transform": {
                "type": "matrix",
                "matrix": [[0, 2, 0, 0], [-2, 0, 0, 0], [0, 0, 2, 0], [10, 0, 0, 1]],
            },
            "points": [[1, 0, 0], [0, 1, 0]],
        },
    },
}


@router.post(
    "/transform/apply",
    summary="Transform points by a 4x4 matrix",
    description="(x' y' z' 1) = (x y z 1) M in row convention (M (x y z 1)ᵀ in column "
    "convention): for a transform given by parts, scale, then rotate, then translate each "
    "point. The points come out the same whichever `vectors` convention the matrix was "
    "written in. Points are read in `axes` and returned in `output_axes` (P v).\n" + TRANSFORM_DOC,
    responses=PROBLEMS,
)
@serving(binary=POINTS)
def apply_transform(
    body: Annotated[ApplyRequest, Body(openapi_examples=APPLY_EXAMPLES)], settings: AppSettings
) -> ApplyResponse:
    check_count(len(body.points), settings.max_points, ("body", "points"), "points")
    conv = resolve(body)
    C = conv.transforms([body.transform], [("body", "transform")], settings)[0]
    points = transform.apply(C, conv.points(body.points), vectors="column")
    return {"points": conv.points_out(points), "conventions": conv.echo()}


CHAIN_EXAMPLES = {
    "model-then-parent": {
        "summary": "A model transform, then its parent's (a pure translation)",
        "value": {
            "unit": "deg",
            "transforms": [
                SRT,
                {
                    "type": "srt",
                    "translation": [0, 5, 0],
                    "rotation": {"type": "cardan", "angles": [0, 0, 0]},
                },
            ],
        },
    },
}


@router.post(
    "/transform/compose",
    summary="Chain 4x4 transforms in application order",
    description="The single transform equal to applying `transforms[0]` first, then "
    "`transforms[1]`, and so on: M₁ M₂ ⋯ Mₙ in row convention (Mₙ ⋯ M₁ in column convention). "
    "Each item is a matrix or parts.\n" + TRANSFORM_DOC,
    responses=PROBLEMS,
)
def compose_transforms(
    body: Annotated[ComposeTransformsRequest, Body(openapi_examples=CHAIN_EXAMPLES)],
    settings: AppSettings,
) -> MatrixResponse:
    count = len(body.transforms)
    check_count(count, settings.max_rotations, ("body", "transforms"), "transforms")
    conv = resolve(body)
    locs = [("body", "transforms", i) for i in range(count)]
    C = transform.chain(conv.transforms(body.transforms, locs, settings), vectors="column")
    return {"matrix": conv.matrix4_out(C), "conventions": conv.echo()}


INVERSE_EXAMPLES = {
    "undo": {
        "summary": "Undo scale 2, turn 90° about Z, move 10 along X",
        "value": {"unit": "deg", "transform": SRT},
    },
}


@router.post(
    "/transform/inverse",
    summary="Inverse of a 4x4 affine transform",
    description="The transform that undoes `transform`: [A t; 0 1]⁻¹ = [A⁻¹ −A⁻¹t; 0 1] "
    "in column form (the transpose in row convention). A singular matrix (a zero scale) "
    "has no inverse and is rejected (`singular-matrix`).\n" + TRANSFORM_DOC,
    responses=PROBLEMS,
)
def invert_transform(
    body: Annotated[InverseRequest, Body(openapi_examples=INVERSE_EXAMPLES)],
    settings: AppSettings,
) -> MatrixResponse:
    conv = resolve(body)
    C = conv.transforms([body.transform], [("body", "transform")], settings)[0]
    # singular: a zero scale, or a flattening matrix; the error names the field it came from
    given = "matrix" if isinstance(body.transform, MatrixTransformIn) else "scale"
    with sources(matrix=("body", "transform", given)):
        inverse = transform.inverse(C, vectors="column")
    return {"matrix": conv.matrix4_out(inverse), "conventions": conv.echo()}
