"""Conversions, composition, relative rotations and rotating points."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body

from ...core import quaternion
from ..conventions import CONVENTIONS_DOC, resolve
from ..errors import check_count
from ..openapi import PROBLEMS
from ..routing import AppSettings, Binary, OperationRoute, binary_example, serving
from ..schemas.rotations import (
    ComposeRequest,
    ComposeResponse,
    ConvertBatchResponse,
    ConvertRequest,
    ConvertResponse,
    RelativeRequest,
    RelativeResponse,
    RotateRequest,
    RotateResponse,
)

router = APIRouter(prefix="/v1", tags=["rotations"], route_class=OperationRoute)

CONVERT_EXAMPLES = {
    "cardan-to-all": {
        "summary": "Cardan angles (the design document's default) to every form",
        "value": {"rotation": {"type": "cardan", "angles": [0.1, 0.2, 0.3]}},
    },
    "quaternion-to-matrix": {
        "summary": "A quaternion to a column-convention, right-handed matrix (scipy's)",
        "value": {
            "preset": "scipy",
            "rotation": {"type": "quaternion", "w": 0.9239, "x": 0, "y": 0, "z": 0.3827},
            "to": ["matrix"],
        },
    },
    "batch-degrees": {
        "summary": "A batch, in degrees, to ZYX intrinsic (yaw-pitch-roll) angles",
        "value": {
            "unit": "deg",
            "euler": {"sequence": "zyx", "frame": "intrinsic"},
            "to": ["euler", "quaternion"],
            "rotations": [
                {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90},
                {"type": "euler", "sequence": "zxy", "frame": "extrinsic", "angles": [10, 20, 30]},
            ],
        },
    },
    "unity-to-unreal": {
        "summary": "Unity's transform.eulerAngles (10, 20, 30) as an Unreal FRotator",
        "value": {
            "preset": "unity",
            "output_preset": "unreal",
            "rotation": {"type": "euler", "angles": {"x": 10, "y": 20, "z": 30}},
            "to": ["ypr", "quaternion"],
        },
    },
    "blender-to-gltf": {
        "summary": "A Blender rotation (Euler XYZ, radians) as a glTF node rotation",
        "value": {
            "preset": "blender",
            "output_preset": "gltf",
            "rotation": {"type": "euler", "angles": {"x": 0.5, "y": 0, "z": 1.2}},
            "to": ["quaternion", "matrix"],
        },
    },
    "directx-yaw-pitch-roll": {
        "summary": "DirectXMath yaw/pitch/roll, the preset saying what they mean",
        "value": {
            "preset": "directx",
            "rotation": {"type": "ypr", "yaw": 0.3, "pitch": 0.2, "roll": 0.1},
            "to": ["quaternion", "euler"],
        },
    },
}


@router.post(
    "/convert",
    summary="Convert rotations between representations",
    description="Convert one rotation (`rotation`) or a batch (`rotations`) into every form "
    "listed in `to` (default all: quaternion, matrix, cardan, euler, axis_angle, "
    "rotation_vector). Gimbal lock in Cardan/Euler outputs is flagged, not guessed: the third "
    "angle is then 0.\n" + CONVENTIONS_DOC,
    response_model=ConvertResponse | ConvertBatchResponse,
    responses=PROBLEMS,
)
@serving(inline_max_bytes=16 * 1024)  # ~450 rotations, ~10 ms in all forms; larger offloaded
def convert(
    body: Annotated[ConvertRequest, Body(openapi_examples=CONVERT_EXAMPLES)], settings: AppSettings
) -> ConvertResponse | ConvertBatchResponse:
    conv = resolve(body)
    if "rotations" in body.model_fields_set:
        check_count(len(body.rotations), settings.max_rotations, ("body", "rotations"), "rotations")
        locs = [("body", "rotations", i) for i in range(len(body.rotations))]
        q = conv.rotations(body.rotations, locs, settings)
        return {"rotations": conv.render(q, body.to), "conventions": conv.echo()}
    q1 = conv.rotation(body.rotation, ("body", "rotation"), settings)
    return {"rotation": conv.render_one(q1, body.to), "conventions": conv.echo()}


POINTS = Binary(
    result=lambda payload: payload["points"],
    example=binary_example("/v1/rotate", '{"rotation": {"type": "cardan", "angles": [0, 0, 1]}}'),
)


ROTATE_EXAMPLES = {
    "quarter-turn-about-z": {
        "summary": "90° about Z turns (1, 0, 0) into (0, 1, 0)",
        "value": {
            "unit": "deg",
            "rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90},
            "points": [[1, 0, 0], [0, 0, 1]],
        },
    },
    "blender-to-threejs": {
        "summary": "Blender coordinates (z up) in, three.js coordinates (y up) out",
        "value": {
            "preset": "blender",
            "output_preset": "threejs",
            "rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 1.5707963267948966},
            "points": [[1, 0, 0], [0, 1, 0]],
        },
    },
}


@router.post(
    "/rotate",
    summary="Rotate points",
    description="Apply one rotation to every point: v' = v R in row convention, v' = R v in "
    "column convention. The points come out the same whichever `vectors` convention the "
    "rotation's matrix was written in. Points are read in `axes` and returned in "
    "`output_axes` (P v).\n" + CONVENTIONS_DOC,
    responses=PROBLEMS,
)
@serving(binary=POINTS)
def rotate(
    body: Annotated[RotateRequest, Body(openapi_examples=ROTATE_EXAMPLES)],
    settings: AppSettings,
) -> RotateResponse:
    check_count(len(body.points), settings.max_points, ("body", "points"), "points")
    conv = resolve(body)
    q = conv.rotation(body.rotation, ("body", "rotation"), settings)
    return {"points": conv.points_out(quaternion.apply(q, conv.points(body.points))),
            "conventions": conv.echo()}  # fmt: skip


COMPOSE_EXAMPLES = {
    "cardan-by-parts": {
        "summary": "X by 0.1, then Y by 0.2, then Z by 0.3 equals cardan (0.1, 0.2, 0.3)",
        "value": {
            "rotations": [
                {"type": "axis_angle", "axis": [1, 0, 0], "angle": 0.1},
                {"type": "axis_angle", "axis": [0, 1, 0], "angle": 0.2},
                {"type": "axis_angle", "axis": [0, 0, 1], "angle": 0.3},
            ],
            "to": ["cardan", "quaternion"],
        },
    },
}


@router.post(
    "/compose",
    summary="Compose rotations in application order",
    description="The single rotation equal to applying `rotations[0]` first, then "
    "`rotations[1]`, and so on. With `frame: world` (default) each turns about the fixed axes: "
    "q = qₙ ⋯ q₂ q₁, and the row matrix is R₁ R₂ ⋯ Rₙ (column: Rₙ ⋯ R₁). With `frame: body` "
    "each turns about the axes moved by the previous ones: q = q₁ q₂ ⋯ qₙ.\n" + CONVENTIONS_DOC,
    responses=PROBLEMS,
)
def compose(
    body: Annotated[ComposeRequest, Body(openapi_examples=COMPOSE_EXAMPLES)],
    settings: AppSettings,
) -> ComposeResponse:
    check_count(len(body.rotations), settings.max_rotations, ("body", "rotations"), "rotations")
    conv = resolve(body)
    locs = [("body", "rotations", i) for i in range(len(body.rotations))]
    q = quaternion.compose(conv.rotations(body.rotations, locs, settings), body.frame)
    return {"rotation": conv.render_one(q, body.to), "frame": body.frame,
            "conventions": conv.echo()}  # fmt: skip


RELATIVE_EXAMPLES = {
    "yaw-difference": {
        "summary": "From yaw 10° to yaw 40°: 30° about Z",
        "value": {
            "unit": "deg",
            "start": {"type": "cardan", "angles": [0, 0, 10]},
            "end": {"type": "cardan", "angles": [0, 0, 40]},
            "to": ["axis_angle"],
        },
    },
}


@router.post(
    "/relative",
    summary="Relative rotation and angle between two orientations",
    description="The rotation that carries `start` to `end`, and its angle (the geodesic "
    "distance between the two orientations, in [0, π]). With `frame: world` (default) it turns "
    "about the world axes after `start` (q = q_end q̄_start); with `frame: body` about start's "
    "own axes (q = q̄_start q_end). The angle is the same in both.\n" + CONVENTIONS_DOC,
    responses=PROBLEMS,
)
def relative(
    body: Annotated[RelativeRequest, Body(openapi_examples=RELATIVE_EXAMPLES)],
    settings: AppSettings,
) -> RelativeResponse:
    conv = resolve(body)
    q = conv.rotations([body.start, body.end], [("body", "start"), ("body", "end")], settings)
    r = quaternion.relative(q[0], q[1], body.frame)
    angle = float(quaternion.angle_between(q[0], q[1]))
    return {"rotation": conv.render_one(r, body.to), "angle": conv.angle_out(angle),
            "frame": body.frame, "conventions": conv.echo()}  # fmt: skip
