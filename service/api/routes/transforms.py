"""4x4 transforms: compose from parts, decompose, apply to points, chain, invert."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from fastapi import APIRouter

from ...config import Settings
from ...core import handedness, matrix, transform
from ...core._arrays import Array
from ...core.errors import RotationError
from ..conventions import CONVENTIONS_DOC, Conventions, resolve
from ..errors import Loc, located
from ..operations import Binary, binary_example, operation
from ..rotations import check_count, points_in, render_one, request_points, to_quaternions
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
    TransformIn,
    TransformRequest,
)

router = APIRouter(prefix="/v1", tags=["transforms"])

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
"""
)

SRT = {
    "type": "srt",
    "scale": [2, 2, 2],
    "rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90},
    "translation": [10, 0, 0],
}


def _matrices(
    transforms: Sequence[TransformIn], locs: Sequence[Loc], conv: Conventions, settings: Settings
) -> Array:
    """Column-form 4x4 matrices (n, 4, 4) of request transforms, in the output handedness.

    Vectorised per kind: every "srt" item in one call, every "matrix" item in another.
    """
    out = np.empty((len(transforms), 4, 4))
    parts = [i for i, t in enumerate(transforms) if isinstance(t, SrtIn)]
    if parts:
        items = [t for t in transforms if isinstance(t, SrtIn)]
        q = to_quaternions(
            [t.rotation for t in items], [(*locs[i], "rotation") for i in parts], conv, settings
        )
        translation = points_in([t.translation for t in items], conv)
        scale = [t.scale for t in items]
        out[parts] = transform.from_parts(scale, q, translation, vectors="column")
    given = [i for i, t in enumerate(transforms) if isinstance(t, MatrixTransformIn)]
    if given:
        M = [t.matrix for t in transforms if isinstance(t, MatrixTransformIn)]
        try:
            C = transform.check(M, vectors=conv.vectors, tolerance=settings.matrix_tolerance)
        except RotationError as exc:
            raise located(exc, (*locs[given[exc.index[0]]], "matrix")) from None
        out[given] = handedness.mirror_transform(C) if conv.mirrored else C
    return out


def _matrix_out(C: Array, conv: Conventions) -> dict[str, Any]:
    M = matrix.from_column(C, conv.vectors) + 0.0  # + 0.0: no -0.0 in outputs
    return {"matrix": M.tolist(), "conventions": conv.echo()}


@operation(
    router,
    "/transform",
    request=TransformRequest,
    response=MatrixResponse,
    summary="4x4 matrix of a scale, a rotation and a translation",
    description="M = MS MR MP in row convention: scale by `scale` (default (1, 1, 1)) along "
    "the model's axes, then rotate by `rotation`, then translate by `translation` (default "
    "(0, 0, 0)); the translation is the last row. In column convention the transpose.\n"
    + TRANSFORM_DOC,
    examples={
        "scale-rotate-translate": {
            "summary": "Double the size, turn 90° about Z, move 10 along X",
            "value": {"unit": "deg", **{k: v for k, v in SRT.items() if k != "type"}},
        },
        "opengl-column": {
            "summary": "The same in OpenGL's column convention, right-handed",
            "value": {
                "preset": "opengl",
                "unit": "deg",
                **{k: v for k, v in SRT.items() if k != "type"},
            },
        },
    },
)
def compose_transform(body: TransformRequest, settings: Settings) -> dict[str, Any]:
    conv = resolve(body)
    srt = SrtIn(type="srt", scale=body.scale, rotation=body.rotation, translation=body.translation)
    return _matrix_out(_matrices([srt], [("body",)], conv, settings)[0], conv)


@operation(
    router,
    "/transform/decompose",
    request=DecomposeRequest,
    response=DecomposeResponse,
    summary="Split a 4x4 matrix into scale, rotation and translation",
    description="The inverse of `/v1/transform`: the scale factors are the lengths of the "
    "matrix's axes (rows in row convention), the rotation comes out in the forms listed in "
    "`to`, the translation is the last row. Never a wrong rotation: a matrix with shear "
    "(axes not perpendicular) is rejected (`shear`), a singular one (a zero scale) too "
    "(`singular-matrix`); a reflection (determinant < 0) is rejected (`reflection`) unless "
    '`"reflection": "negate_x"` (or y, z) says which scale factor carries the minus sign.\n'
    + TRANSFORM_DOC,
    examples={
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
    },
)
def decompose_transform(body: DecomposeRequest, settings: Settings) -> dict[str, Any]:
    conv = resolve(body)
    tolerance = settings.matrix_tolerance
    try:
        C = transform.check(body.matrix, vectors=conv.vectors, tolerance=tolerance)
        C = handedness.mirror_transform(C) if conv.mirrored else C
        scale, q, translation = transform.to_parts(
            C, vectors="column", tolerance=tolerance, reflection=body.reflection
        )
    except RotationError as exc:
        raise located(exc, ("body", "matrix")) from None
    return {
        "scale": (scale + 0.0).tolist(),
        "rotation": render_one(q, conv, body.to),
        "translation": (translation + 0.0).tolist(),
        "reflection": bool((scale < 0).any()),  # only a reflection makes a scale negative
        "conventions": conv.echo(),
    }


@operation(
    router,
    "/transform/apply",
    request=ApplyRequest,
    binary=Binary(
        result=lambda payload: payload["points"],
        example=binary_example(
            "/v1/transform/apply",
            '{"transform": {"type": "srt", "scale": [2, 2, 2], "translation": [10, 0, 0]}}',
        ),
    ),
    response=ApplyResponse,
    summary="Transform points by a 4x4 matrix",
    description="(x' y' z' 1) = (x y z 1) M in row convention (M (x y z 1)ᵀ in column "
    "convention): for a transform given by parts, scale, then rotate, then translate each "
    "point. The points come out the same whichever `vectors` convention the matrix was "
    "written in. Points are read in `handedness` and returned in `output_handedness`.\n"
    + TRANSFORM_DOC,
    examples={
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
    },
)
def apply_transform(body: ApplyRequest, settings: Settings) -> dict[str, Any]:
    given = request_points(body)
    check_count(len(given), settings.max_points, ("body", "points"), "points")
    conv = resolve(body)
    C = _matrices([body.transform], [("body", "transform")], conv, settings)[0]
    points = points_in(given, conv)
    points = transform.apply(C, points, vectors="column")
    points += 0.0  # no -0.0 in outputs (in place: the array is ours and may hold 1e6 points)
    return {"points": points, "conventions": conv.echo()}


@operation(
    router,
    "/transform/compose",
    request=ComposeTransformsRequest,
    response=MatrixResponse,
    summary="Chain 4x4 transforms in application order",
    description="The single transform equal to applying `transforms[0]` first, then "
    "`transforms[1]`, and so on: M₁ M₂ ⋯ Mₙ in row convention (Mₙ ⋯ M₁ in column convention). "
    "Each item is a matrix or parts.\n" + TRANSFORM_DOC,
    examples={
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
    },
)
def compose_transforms(body: ComposeTransformsRequest, settings: Settings) -> dict[str, Any]:
    count = len(body.transforms)
    check_count(count, settings.max_rotations, ("body", "transforms"), "transforms")
    conv = resolve(body)
    locs = [("body", "transforms", i) for i in range(count)]
    C = transform.chain(_matrices(body.transforms, locs, conv, settings), vectors="column")
    return _matrix_out(C, conv)


@operation(
    router,
    "/transform/inverse",
    request=InverseRequest,
    response=MatrixResponse,
    summary="Inverse of a 4x4 affine transform",
    description="The transform that undoes `transform`: [A t; 0 1]⁻¹ = [A⁻¹ −A⁻¹t; 0 1] "
    "in column form (the transpose in row convention). A singular matrix (a zero scale) "
    "has no inverse and is rejected (`singular-matrix`).\n" + TRANSFORM_DOC,
    examples={
        "undo": {
            "summary": "Undo scale 2, turn 90° about Z, move 10 along X",
            "value": {"unit": "deg", "transform": SRT},
        },
    },
)
def invert_transform(body: InverseRequest, settings: Settings) -> dict[str, Any]:
    conv = resolve(body)
    C = _matrices([body.transform], [("body", "transform")], conv, settings)[0]
    try:
        inverse = transform.inverse(C, vectors="column")
    except RotationError as exc:  # singular: a zero scale, or a flattening matrix
        field = "matrix" if isinstance(body.transform, MatrixTransformIn) else "scale"
        raise located(exc, ("body", "transform", field)) from None
    return _matrix_out(inverse, conv)
