"""Conversions, inverses, composition, relative rotations and rotating points, one at a time
or element by element."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated, Any, TypedDict

import numpy as np
from fastapi import APIRouter, Body

from ...config import Settings
from ...core import Array, quaternion
from ...core.errors import LengthMismatchError
from ..conventions import CONVENTIONS_DOC, Conventions, resolve
from ..errors import INDEX, ApiError, Loc, check_count, domain_problem, item, sources
from ..openapi import PROBLEMS
from ..routing import AppSettings, Binary, OperationRoute, binary_example, serving
from ..schemas.common import ConventionsOut, RotationIn
from ..schemas.rotations import (
    ComposeBatchResponse,
    ComposeRequest,
    ComposeResponse,
    ConvertBatchResponse,
    ConvertRequest,
    ConvertResponse,
    InverseRotationRequest,
    RelativeBatchResponse,
    RelativeRequest,
    RelativeResponse,
    RotateRequest,
    RotateResponse,
)

# Routes are matched in the order they are defined, FastAPI passing over each one before ours
# twice per request (~1 µs each time): convert and rotate, the most asked for, come first.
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
    "mrp-and-davenport": {
        "summary": "MRP in, z-x-z Davenport angles and MRP out",
        "value": {
            "unit": "deg",
            "rotation": {"type": "mrp", "vector": [0.1, -0.2, 0.05]},
            "davenport": {"axes": [[0, 0, 1], [1, 0, 0], [0, 0, 1]], "frame": "intrinsic"},
            "to": ["davenport", "mrp", "quaternion"],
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


def batch(
    conv: Conventions, rotations: Sequence[RotationIn], field: str, settings: Settings
) -> Array:
    """Unit quaternions (n, 4) of the request list ``field``, its length checked first."""
    check_count(len(rotations), settings.max_rotations, ("body", field), "rotations")
    return conv.rotations(rotations, [("body", field, i) for i in range(len(rotations))], settings)


def mismatch(loc: Loc, message: str) -> ApiError:
    return domain_problem(LengthMismatchError(message), loc)


class ConvertArray(TypedDict):
    array: Array
    conventions: ConventionsOut


def _convert_quaternions(body: ConvertRequest, conv: Conventions, settings: Settings) -> Array:
    """The request's rotations (n, 4) (one for `rotation`), from JSON or a binary body."""
    rows: Any = body.rotations
    if isinstance(rows, np.ndarray):  # a binary body of quaternions (w, x, y, z)
        if not len(rows):  # as JSON `rotations: []` is refused by the schema
            msg = "the binary body holds no rotations: send at least one row (w, x, y, z)"
            raise ApiError("validation-error", msg, [item(("body", "rotations"), msg, "too_short")])
        check_count(len(rows), settings.max_rotations, ("body", "rotations"), "rotations")
        with sources(quaternion=("body", "rotations", INDEX)):
            return conv.quaternions(rows)
    if "rotations" in body.model_fields_set:
        return batch(conv, body.rotations, "rotations", settings)
    return conv.rotation(body.rotation, ("body", "rotation"), settings)[None]


def convert_array(body: ConvertRequest, settings: AppSettings) -> ConvertArray:
    """/v1/convert answering one array (``Accept: application/x-npy``): the one form of `to`."""
    if len(body.to) != 1:
        msg = "a binary answer holds one form: name exactly one in `to` (or accept JSON)"
        raise ApiError("validation-error", msg, [item(("body", "to"), msg, "one_form")])
    conv = resolve(body)
    q = _convert_quaternions(body, conv, settings)
    return {"array": conv.form_array(q, body.to[0]), "conventions": conv.echo()}


QUATERNIONS = Binary(
    result=lambda payload: payload["array"],
    answer=convert_array,
    field="rotations",
    columns=4,
    items="the quaternions of `rotations`",
    row="w x y z per rotation, scalar first",
    example="curl -s http://127.0.0.1:8000/v1/convert -H 'content-type: application/x-npy' "
    "-H 'accept: application/x-npy' --url-query 'request={\"to\": [\"matrix\"]}' "
    "--data-binary @quaternions.npy -o matrices.npy",
    shape="with exactly one form in `to`, that form for every rotation: quaternion (n, 4) "
    "w x y z; matrix (n, 3, 3) in `vectors` convention; cardan, euler, rotation_vector, mrp, "
    "davenport (n, 3); ypr (n, 3) yaw pitch roll; axis_angle (n, 4) axis x y z, angle. No "
    "gimbal-lock flags; a JSON `rotation` answers n = 1",
)


@router.post(
    "/convert",
    summary="Convert rotations between representations",
    description="Convert one rotation (`rotation`) or a batch (`rotations`) into every form "
    "listed in `to` (default all: quaternion, matrix, cardan, euler, axis_angle, "
    "rotation_vector, mrp, and davenport when the request gives its `davenport` axes). Gimbal "
    "lock in Cardan/Euler/Davenport outputs is flagged, not guessed: the third angle is then "
    "0. `mrp` (modified Rodrigues parameters, axis · tan(angle/4)) is dimensionless: `unit` "
    "does not apply to it. `davenport` angles are about the request's `davenport.axes` "
    "(given in the input coordinates and answered re-expressed in the output ones, as the "
    "directions they are: with a mirror between them the angles change sign as any angle "
    "does).\n" + CONVENTIONS_DOC,
    response_model=ConvertResponse | ConvertBatchResponse,
    responses=PROBLEMS,
)
@serving(inline_max_bytes=16 * 1024, binary=QUATERNIONS)  # ~450 rotations, ~10 ms in all forms
def convert(
    body: Annotated[ConvertRequest, Body(openapi_examples=CONVERT_EXAMPLES)], settings: AppSettings
) -> ConvertResponse | ConvertBatchResponse:
    conv = resolve(body)
    if "rotations" in body.model_fields_set:
        q = _convert_quaternions(body, conv, settings)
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
    "paired": {
        "summary": "Point i turned by rotation i",
        "value": {
            "unit": "deg",
            "rotations": [
                {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90},
                {"type": "axis_angle", "axis": [1, 0, 0], "angle": 90},
            ],
            "points": [[1, 0, 0], [0, 1, 0]],
        },
    },
    "one-point-many-rotations": {
        "summary": "Every rotation applied to one point",
        "value": {
            "unit": "deg",
            "rotations": [
                {"type": "cardan", "angles": [0, 0, 0]},
                {"type": "cardan", "angles": [0, 0, 90]},
                {"type": "cardan", "angles": [0, 0, 180]},
            ],
            "points": [[1, 0, 0]],
        },
    },
}


@router.post(
    "/rotate",
    summary="Rotate points",
    description="Apply one rotation (`rotation`) to every point, or rotations element by "
    "element (`rotations`): point i by rotation i when there are as many points as "
    "rotations, every rotation on the point when one point is given (and one rotation on "
    "every point when one rotation is given); other lengths are a 422 `length-mismatch`. "
    "v' = v R in row convention, v' = R v in column convention: the points come out the same "
    "whichever `vectors` convention the rotation's matrix was written in. Points are read in "
    "`axes` and returned in `output_axes` (P v).\n" + CONVENTIONS_DOC,
    responses=PROBLEMS,
)
@serving(binary=POINTS)
def rotate(
    body: Annotated[RotateRequest, Body(openapi_examples=ROTATE_EXAMPLES)],
    settings: AppSettings,
) -> RotateResponse:
    check_count(len(body.points), settings.max_points, ("body", "points"), "points")
    conv = resolve(body)
    points = conv.points(body.points)
    if "rotations" in body.model_fields_set:
        n, m = len(body.rotations), len(points)
        if n != m and 1 not in (n, m):
            raise mismatch(("body", "points"), f"{m} points for {n} rotations: give as many "
                           "points as rotations, or one point (or one rotation)")  # fmt: skip
        q = batch(conv, body.rotations, "rotations", settings)
        turned = quaternion.apply(q[0] if n == 1 else q, points)
    else:
        turned = quaternion.apply(conv.rotation(body.rotation, ("body", "rotation"), settings),
                                  points)  # fmt: skip
    return {"points": conv.points_out(turned), "conventions": conv.echo()}


INVERSE_EXAMPLES = {
    "one": {
        "summary": "The inverse of 90° about Z is −90° about Z",
        "value": {
            "unit": "deg",
            "rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90},
            "to": ["axis_angle", "quaternion"],
        },
    },
    "batch": {
        "summary": "Inverses of a batch, as Cardan angles",
        "value": {
            "unit": "deg",
            "rotations": [
                {"type": "cardan", "angles": [10, 20, 30]},
                {"type": "quaternion", "w": 0, "x": 1, "y": 0, "z": 0},
            ],
            "to": ["cardan"],
        },
    },
}


@router.post(
    "/inverse",
    summary="Invert rotations",
    description="The inverse of one rotation (`rotation`) or of each of a batch (`rotations`): "
    "the rotation that undoes it, q⁻¹ = q̄ (the transposed matrix, in either `vectors` "
    "convention). It is the inverse in the output coordinates, which is the same rotation "
    "whichever coordinates it is computed in.\n" + CONVENTIONS_DOC,
    response_model=ConvertResponse | ConvertBatchResponse,
    responses=PROBLEMS,
)
@serving(inline_max_bytes=16 * 1024)  # as convert
def inverse(
    body: Annotated[InverseRotationRequest, Body(openapi_examples=INVERSE_EXAMPLES)],
    settings: AppSettings,
) -> ConvertResponse | ConvertBatchResponse:
    conv = resolve(body)
    if "rotations" in body.model_fields_set:
        q = batch(conv, body.rotations, "rotations", settings)
        return {"rotations": conv.render(quaternion.conjugate(q), body.to),
                "conventions": conv.echo()}  # fmt: skip
    q1 = conv.rotation(body.rotation, ("body", "rotation"), settings)
    return {"rotation": conv.render_one(quaternion.conjugate(q1), body.to),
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
    "batches": {
        "summary": "Element by element: each of two rotations, then one common turn",
        "value": {
            "unit": "deg",
            "batches": [
                [
                    {"type": "cardan", "angles": [90, 0, 0]},
                    {"type": "cardan", "angles": [0, 90, 0]},
                ],
                [{"type": "axis_angle", "axis": [0, 0, 1], "angle": 90}],
            ],
            "to": ["quaternion"],
        },
    },
}


@router.post(
    "/compose",
    summary="Compose rotations in application order",
    description="The single rotation equal to applying `rotations[0]` first, then "
    "`rotations[1]`, and so on. With `frame: world` (default) each turns about the fixed axes: "
    "q = qₙ ⋯ q₂ q₁, and the row matrix is R₁ R₂ ⋯ Rₙ (column: Rₙ ⋯ R₁). With `frame: body` "
    "each turns about the axes moved by the previous ones: q = q₁ q₂ ⋯ qₙ. Element by element, "
    "`batches` = [[a₁ … a_N], [b₁ … b_N], …] answers `rotations` with item i = aᵢ, then bᵢ, "
    "then … (in `frame` as above); a list of one rotation stands for N copies of it, other "
    "lengths are a 422 `length-mismatch`. Every rotation sent counts towards the limit.\n"
    + CONVENTIONS_DOC,
    response_model=ComposeResponse | ComposeBatchResponse,
    responses=PROBLEMS,
)
@serving(inline_max_bytes=16 * 1024)  # as convert
def compose(
    body: Annotated[ComposeRequest, Body(openapi_examples=COMPOSE_EXAMPLES)],
    settings: AppSettings,
) -> ComposeResponse | ComposeBatchResponse:
    conv = resolve(body)
    if "batches" in body.model_fields_set:
        lengths = [len(b) for b in body.batches]
        check_count(sum(lengths), settings.max_rotations, ("body", "batches"), "rotations")
        n = max(lengths)
        for i, length in enumerate(lengths):
            if length not in (1, n):
                raise mismatch(("body", "batches", i), f"batch {i} has {length} rotations, "
                               f"others {n}: give N rotations in each list, or one")  # fmt: skip
        flat = [r for b in body.batches for r in b]
        locs = [("body", "batches", i, j) for i, b in enumerate(body.batches)
                for j in range(len(b))]  # fmt: skip
        q = conv.rotations(flat, locs, settings)
        parts = np.split(q, np.cumsum(lengths)[:-1])
        stacked = np.stack([np.broadcast_to(p, (n, 4)) for p in parts], axis=1)  # (n, k, 4)
        return {"rotations": conv.render(quaternion.compose(stacked, body.frame), body.to),
                "frame": body.frame, "conventions": conv.echo()}  # fmt: skip
    q1 = quaternion.compose(batch(conv, body.rotations, "rotations", settings), body.frame)
    return {"rotation": conv.render_one(q1, body.to), "frame": body.frame,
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
    "pairs": {
        "summary": "Element by element: starts[i] to ends[i]",
        "value": {
            "unit": "deg",
            "starts": [
                {"type": "cardan", "angles": [0, 0, 0]},
                {"type": "cardan", "angles": [0, 0, 10]},
            ],
            "ends": [
                {"type": "cardan", "angles": [90, 0, 0]},
                {"type": "cardan", "angles": [0, 0, 40]},
            ],
            "to": ["rotation_vector"],
        },
    },
}


@router.post(
    "/relative",
    summary="Relative rotation and angle between two orientations",
    description="The rotation that carries `start` to `end`, and its angle (the geodesic "
    "distance between the two orientations, in [0, π]). With `frame: world` (default) it turns "
    "about the world axes after `start` (q = q_end q̄_start); with `frame: body` about start's "
    "own axes (q = q̄_start q_end). The angle is the same in both. Element by element, "
    "`starts` and `ends` (equal lengths, else a 422 `length-mismatch`; both count towards the "
    "rotation limit) answer `rotations` and `angles`, item i from starts[i] to ends[i].\n"
    + CONVENTIONS_DOC,
    response_model=RelativeResponse | RelativeBatchResponse,
    responses=PROBLEMS,
)
@serving(inline_max_bytes=16 * 1024)  # as convert
def relative(
    body: Annotated[RelativeRequest, Body(openapi_examples=RELATIVE_EXAMPLES)],
    settings: AppSettings,
) -> RelativeResponse | RelativeBatchResponse:
    conv = resolve(body)
    if "starts" in body.model_fields_set:
        n = len(body.starts)
        if len(body.ends) != n:
            raise mismatch(("body", "ends"), f"{len(body.ends)} ends for {n} starts: give "
                           "them in pairs")  # fmt: skip
        check_count(2 * n, settings.max_rotations, ("body", "starts"), "rotations")
        locs = [("body", "starts", i) for i in range(n)] + [("body", "ends", i) for i in range(n)]
        q = conv.rotations([*body.starts, *body.ends], locs, settings)
        start, end = q[:n], q[n:]
        angles = conv.angles_out(quaternion.angle_between(start, end)).tolist()
        return {"rotations": conv.render(quaternion.relative(start, end, body.frame), body.to),
                "angles": angles, "frame": body.frame, "conventions": conv.echo()}  # fmt: skip
    q = conv.rotations([body.start, body.end], [("body", "start"), ("body", "end")], settings)
    r = quaternion.relative(q[0], q[1], body.frame)
    angle = float(quaternion.angle_between(q[0], q[1]))
    return {"rotation": conv.render_one(r, body.to), "angle": conv.angle_out(angle),
            "frame": body.frame, "conventions": conv.echo()}  # fmt: skip
