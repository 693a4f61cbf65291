"""Models shared by every family of operations: rotations in and out, conventions, problems.

Requests are pydantic models and strict: unknown fields are rejected, numbers must be finite JSON
numbers (no NaN, Infinity, booleans or numeric strings), and rotations are a union tagged by
``type``. Optional request fields have defaults, never ``null``; which ones a client set is read
from ``model_fields_set`` (so a preset can fill in the rest). Every list stops at its first
invalid item (``FailFast``), so that a body of a million bad values costs one error, not a
million.

Responses are ``TypedDict``s: what the handlers build and return, and what the OpenAPI document
shows. They never contain ``null``: a field that was not asked for is absent (``NotRequired``).
Large arrays (points, frames) travel as NumPy arrays (:data:`ArrayOut`), encoded by orjson.

The vocabularies (Euler sequences, frames, vector conventions, ...) are the core's, imported.
"""

from __future__ import annotations

from itertools import chain
from typing import Annotated, Any, Literal, NotRequired, Self, TypeVar, get_args

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    FailFast,
    Field,
    GetCoreSchemaHandler,
    GetJsonSchemaHandler,
    PlainValidator,
    ValidationError,
    WithJsonSchema,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError, core_schema
from typing_extensions import TypedDict

from ...core import Array, axes, euler, matrix, quaternion

FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]


def _whole(value: Any) -> Any:
    """4.0 -> 4: JSON Schema counts a number with no fractional part as an integer."""
    return int(value) if isinstance(value, float) and value.is_integer() else value


#: Put last in ``Annotated[int, Field(...), WHOLE]``: accept an integer as JSON Schema defines
#: one, 4 or a number with no fractional part such as 4.0; other floats, strings and booleans
#: are still rejected (strict int validation). It must come after the bounds, or pydantic's JSON
#: schema loses them.
WHOLE = BeforeValidator(_whole)
Vec3 = tuple[FiniteFloat, FiniteFloat, FiniteFloat]
Mat3 = tuple[Vec3, Vec3, Vec3]

EulerSequence = euler.Sequence
EulerFrame = euler.Frame
Vectors = matrix.Vectors
Handedness = axes.Handedness
CompositionFrame = quaternion.Frame
Unit = Literal["rad", "deg"]
Preset = Literal[
    "dxlib", "directx", "opengl", "scipy", "ros", "unity", "unreal", "blender", "godot",
    "threejs", "gltf", "babylon", "opencv", "ned",
]  # fmt: skip
PRESETS: tuple[Preset, ...] = get_args(Preset)
OutputForm = Literal[
    "quaternion", "matrix", "cardan", "euler", "axis_angle", "rotation_vector", "ypr", "mrp",
    "davenport",
]  # fmt: skip
OUTPUT_FORMS: tuple[OutputForm, ...] = (
    "quaternion",
    "matrix",
    "cardan",
    "euler",
    "axis_angle",
    "rotation_vector",
    "ypr",  # only where the output preset names yaw, pitch and roll
    "mrp",
    "davenport",  # only with the request's `davenport` axes
)
#: An axis system such as "RUF": validated by the core (whose errors say which pair repeats),
#: documented as the 48 systems.
AxesName = Annotated[
    str,
    WithJsonSchema(
        {"type": "string", "enum": list(axes.SYSTEMS),
         "description": "What +x, +y and +z point to: R/L, U/D, F/B, each pair once."}
    ),
]  # fmt: skip


Item = TypeVar("Item")
#: ``list[Item]`` that stops validating at its first invalid item (see the module doc).
FastList = Annotated[list[Item], FailFast()]


def _no_default(schema: dict[str, Any]) -> None:
    """Drop ``default`` from a field's schema where the real default comes from the preset."""
    schema.pop("default", None)


def exactly_one(model: BaseModel, first: str, second: str) -> None:
    """For a model validator: a 422 at ``second`` when both fields are given, at ``first``
    (missing) when neither is. The JSON schema says the same with a ``oneOf`` of ``required``."""
    # A field that arrived as the binary body holds an array (the route's fields model,
    # routing.OperationRoute._fields_model, defaults it to one): it counts as given.
    given = [
        name
        for name in (first, second)
        if name in model.model_fields_set or isinstance(getattr(model, name), np.ndarray)
    ]
    if len(given) == 1:
        return
    if given:
        error = PydanticCustomError("one_of", f"give `{first}` or `{second}`, not both")
        detail = InitErrorDetails(type=error, loc=(second,), input=getattr(model, second))
    else:
        detail = InitErrorDetails(type="missing", loc=(first,), input={})
    raise ValidationError.from_exception_data(type(model).__name__, [detail])


def one_of(first: str, second: str) -> ConfigDict:
    """The JSON schema of a request that needs exactly one of two fields."""
    return ConfigDict(json_schema_extra={"oneOf": [{"required": [first]}, {"required": [second]}]})


class Strict(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid")


class _PointArray:
    """A JSON list of (x, y, z) points, validated like ``list[Vec3]`` and handed to the handler
    as one (n, 3) float64 array. A binary body's array (:mod:`service.api.arrays`) is put in
    the same field, so handlers see one type whichever way the points came."""

    @classmethod
    def __get_pydantic_core_schema__(
        cls, source: Any, handler: GetCoreSchemaHandler
    ) -> core_schema.CoreSchema:
        listed = handler.generate_schema(FastList[Vec3])
        as_array = core_schema.no_info_after_validator_function(_points_array, listed)
        return core_schema.json_or_python_schema(
            json_schema=as_array,
            python_schema=core_schema.union_schema(
                [core_schema.is_instance_schema(np.ndarray), as_array]
            ),
        )


def _points_array(points: list[tuple[float, float, float]]) -> Array:
    # fromiter over the flattened tuples: twice as fast as np.array on a list of tuples (which
    # first walks the nesting to find the shape and type), 65 against 129 µs per 1,000 points
    flat = chain.from_iterable(points)
    return np.fromiter(flat, np.float64, count=3 * len(points)).reshape(-1, 3)


PointsIn = Annotated[Array, _PointArray]


def _array(value: Any) -> Array:
    return np.asarray(value, dtype=np.float64)


def numbers(n: int) -> dict[str, Any]:
    """The JSON schema of an array of ``n`` numbers."""
    return {"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n}


# Response fields that hold NumPy arrays, documented as the JSON they encode to.
PointsOut = Annotated[
    Array, PlainValidator(_array), WithJsonSchema({"type": "array", "items": numbers(3)})
]
Floats3 = Annotated[list[float], Field(min_length=3, max_length=3)]
Floats4 = Annotated[list[float], Field(min_length=4, max_length=4)]
Matrix3Out = Annotated[list[Floats3], Field(min_length=3, max_length=3)]
Matrix4Out = Annotated[list[Floats4], Field(min_length=4, max_length=4)]


# --- rotations (input) ------------------------------------------------------------------------


class CardanIn(Strict):
    """Cardan angles: X, then Y, then Z, about the fixed axes (v' = v Rx Ry Rz in row form)."""

    type: Literal["cardan"]
    angles: Vec3 = Field(description="(θx, θy, θz) in the request's unit.")


class AnglesByAxis(Strict):
    """Euler angles named by the axis they turn about (Tait–Bryan sequences only)."""

    x: FiniteFloat
    y: FiniteFloat
    z: FiniteFloat


class EulerIn(Strict):
    """Euler angles of any of the 12 sequences, extrinsic (fixed axes) or intrinsic (moving).
    ``sequence`` and ``frame`` default to the preset's (read ``model_fields_set``: the model
    defaults are placeholders, replaced by the conventions before any use)."""

    type: Literal["euler"]
    sequence: EulerSequence = Field(
        "xyz",
        description="Three lowercase axes, e.g. 'zxy' or 'zxz'. Default: the preset's.",
        json_schema_extra=_no_default,
    )
    frame: EulerFrame = Field(
        "extrinsic",
        description="'extrinsic': about the fixed world axes; 'intrinsic': about the body axes. "
        "Default: the preset's.",
        json_schema_extra=_no_default,
    )
    angles: Vec3 | AnglesByAxis = Field(
        union_mode="left_to_right",  # a list is the common case: no second try
        description="Angles in sequence order, or (Tait–Bryan sequences) an object keyed by "
        'axis, `{"x", "y", "z"}`, as engines take them; in the request\'s unit.',
    )


class YprIn(Strict):
    """Yaw, pitch and roll as the preset defines them (axes, signs and order: `GET
    /v1/presets`); only presets whose engine names them have one (else 422 `no-ypr`)."""

    type: Literal["ypr"]
    yaw: FiniteFloat = Field(description="In the request's unit.")
    pitch: FiniteFloat = Field(description="In the request's unit.")
    roll: FiniteFloat = Field(description="In the request's unit.")


class AxisAngleIn(Strict):
    """Rotation by ``angle`` about ``axis`` (any non-zero length)."""

    type: Literal["axis_angle"]
    axis: Vec3 = Field(description="Rotation axis; normalised here. A zero axis is an error.")
    angle: FiniteFloat = Field(description="Angle in the request's unit.")


class RotationVectorIn(Strict):
    """Rotation vector: axis times angle (in the request's unit)."""

    type: Literal["rotation_vector"]
    vector: Vec3


class QuaternionIn(Strict):
    """Quaternion w + ix + jy + kz (scalar first by name, Hamilton product), normalised on input."""

    type: Literal["quaternion"]
    w: FiniteFloat
    x: FiniteFloat
    y: FiniteFloat
    z: FiniteFloat


class MatrixIn(Strict):
    """3x3 rotation matrix in the request's ``vectors`` convention."""

    type: Literal["matrix"]
    matrix: Mat3 = Field(
        description="Rows of the matrix. Must be orthonormal with det +1 within the server's "
        "tolerance (default 1e-6 on max |RᵀR − I|)."
    )
    orthonormalize: bool = Field(
        False,
        description="Replace a non-orthonormal matrix (det > 0) by its nearest rotation (SVD) "
        "instead of rejecting it.",
    )


class MrpIn(Strict):
    """Modified Rodrigues parameters: axis times tan(angle / 4). Dimensionless (`unit` does not
    apply); any finite vector (p and its shadow −p/|p|² are the same rotation)."""

    type: Literal["mrp"]
    vector: Vec3


class DavenportIn(Strict):
    """Davenport angles: turns about three given axes, each perpendicular to the next (scipy's
    from_davenport). The axes are in the request's coordinates, any non-zero lengths."""

    type: Literal["davenport"]
    axes: Mat3 = Field(
        description="Three axes, one per row; the first and second, and the second and third, "
        "perpendicular to within 1e-7 once normalised (the first and third at any angle)."
    )
    frame: EulerFrame = Field(
        description="'extrinsic': about the fixed axes, the first axis first; 'intrinsic': "
        "about the body's axes as they move."
    )
    angles: Vec3 = Field(description="Angles in axis order, in the request's unit.")


#: The identity rotation, the default of optional rotation fields.
IDENTITY = CardanIn(type="cardan", angles=(0.0, 0.0, 0.0))

RotationIn = Annotated[
    CardanIn
    | EulerIn
    | AxisAngleIn
    | RotationVectorIn
    | QuaternionIn
    | MatrixIn
    | YprIn
    | MrpIn
    | DavenportIn,
    Field(discriminator="type"),
]


# --- the Davenport output: its axes and frame ------------------------------------------------


class DavenportSpec(Strict):
    """Which Davenport angles to output."""

    axes: Mat3 = Field(
        description="Three axes, one per row, in the request's coordinates (re-expressed in the "
        "output's); the first and second, and the second and third, perpendicular."
    )
    frame: EulerFrame


_XYZ_EXTRINSIC = DavenportSpec(axes=((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
                               frame="extrinsic")  # fmt: skip
#: In the JSON schema: `to` may hold "davenport" only when the request says which angles.
_DAVENPORT_NEEDS_AXES = [
    {"required": ["davenport"]},
    {"properties": {"to": {"items": {"not": {"const": "davenport"}}}}},
]


class DavenportOutput(Strict):
    """The `davenport` field of requests that answer rotations in the forms of `to`: the
    Davenport output is given only with it (and is then part of the default `to`)."""

    davenport: DavenportSpec = Field(
        default_factory=lambda: _XYZ_EXTRINSIC,
        description="Axes and frame of the 'davenport' output, which is given only when this "
        "is (and then by default).",
        json_schema_extra=_no_default,
    )

    @model_validator(mode="after")
    def _davenport_needs_axes(self) -> Self:
        given = self.model_fields_set
        if "davenport" in getattr(self, "to", ()) and "to" in given and "davenport" not in given:
            detail = InitErrorDetails(type="missing", loc=("davenport",), input={})
            raise ValidationError.from_exception_data(type(self).__name__, [detail])
        return self

    @classmethod
    def __get_pydantic_json_schema__(
        cls, schema: core_schema.CoreSchema, handler: GetJsonSchemaHandler
    ) -> dict[str, Any]:
        json_schema = handler(schema)
        target = handler.resolve_ref_schema(json_schema)
        if "to" in target.get("properties", {}):
            target["anyOf"] = _DAVENPORT_NEEDS_AXES
        return json_schema


# --- conventions ------------------------------------------------------------------------------


class EulerSpec(Strict):
    """Which Euler angles to output."""

    sequence: EulerSequence
    frame: EulerFrame


class ConventionsIn(Strict):
    """Request-level conventions. Unset fields come from ``preset``; set ones override it."""

    preset: Preset = Field(
        "dxlib",
        description="The conventions of an engine or library: axes, vectors, the Euler "
        "sequence and frame (for Euler inputs that omit them and for the 'euler' output), the "
        "unit and, where the engine names them, yaw/pitch/roll. dxlib (default): RUF, row, "
        "Euler xyz extrinsic, rad. `GET /v1/presets` lists every preset with all its fields.",
    )
    output_preset: Preset = Field(
        "dxlib",
        description="The conventions of the response, from another engine: its axes, "
        "vectors, Euler output, unit and yaw/pitch/roll (e.g. `preset: unity, output_preset: "
        "unreal`). Default: `preset`. Explicit fields win over both presets.",
        json_schema_extra=_no_default,
    )
    axes: AxesName = Field(
        "RUF",
        description="The coordinate system of the inputs: what +x, +y, +z point to (R/L, U/D, "
        "F/B), e.g. RUF (DX Library, Unity), RUB (OpenGL, three.js), RFU (Blender), FRU "
        "(Unreal), FLU (ROS). Default: the preset's.",
        json_schema_extra=_no_default,
    )
    output_axes: AxesName = Field(
        "RUF",
        description="The coordinate system of every output: points, matrices, quaternions, "
        "angles and vectors are re-expressed in it. Default: output_preset's, else `axes`.",
        json_schema_extra=_no_default,
    )
    vectors: Vectors = Field(
        "row",
        description="How matrices are written: 'row' (v' = v M) or 'column' (v' = M v); in the "
        "request and, unless `output_vectors` or `output_preset` says otherwise, the "
        "response. Default from the preset.",
        json_schema_extra=_no_default,
    )
    output_vectors: Vectors = Field(
        "row",
        description="How the response's matrices are written. Default: `vectors` if given, "
        "else output_preset's, else the preset's.",
        json_schema_extra=_no_default,
    )
    handedness: Handedness = Field(
        "left",
        description="Shorthand for the input axes: 'left' = RUF, 'right' = RUB (a preset's "
        "axes of that handedness are kept). Must agree with `axes` when both are given.",
        json_schema_extra=_no_default,
    )
    output_handedness: Handedness = Field(
        "left",
        description="Shorthand for the output axes, like `handedness`; a different handedness "
        "from the input mirrors z. Must agree with `output_axes` when both are given.",
        json_schema_extra=_no_default,
    )
    unit: Unit = Field(
        "rad",
        description="Unit of every angle in the request and response. Default from the preset "
        "(deg for unity and unreal).",
        json_schema_extra=_no_default,
    )
    output_unit: Unit = Field(
        "rad",
        description="Unit of the response's angles. Default: `unit` if given, else "
        "output_preset's, else the preset's.",
        json_schema_extra=_no_default,
    )
    # default_factory, not a default: pydantic deep-copies a mutable default for every request
    euler: EulerSpec = Field(
        default_factory=lambda: EulerSpec(sequence="xyz", frame="extrinsic"),
        description="Sequence and frame of the 'euler' output. Default from output_preset, else "
        "the preset.",
        json_schema_extra=_no_default,
    )


class RotationRequest(ConventionsIn, DavenportOutput):
    """A request whose answer contains rotations."""

    to: FastList[OutputForm] = Field(
        default_factory=lambda: list(OUTPUT_FORMS),
        min_length=1,
        description="Output forms to include (default: all).",
    )


# --- outputs ----------------------------------------------------------------------------------


class QuaternionOut(TypedDict):
    """Unit quaternion, canonical sign (w >= 0)."""

    w: float
    x: float
    y: float
    z: float


class CardanOut(TypedDict):
    angles: Annotated[Floats3, Field(description="(θx, θy, θz): X, then Y, then Z.")]
    gimbal_lock: Annotated[
        bool,
        Field(description="θy is within 1e-7 rad of ±90°: only θx ± θz is determined; θz is 0."),
    ]


class AnglesByAxisOut(TypedDict):
    x: float
    y: float
    z: float


class EulerOut(TypedDict):
    sequence: EulerSequence
    frame: EulerFrame
    angles: Floats3
    gimbal_lock: Annotated[
        bool,
        Field(
            description="The middle angle is within 1e-7 rad of its singular value; the third "
            "angle is then set to 0."
        ),
    ]
    by_axis: NotRequired[
        Annotated[
            AnglesByAxisOut,
            Field(
                description="Tait–Bryan sequences: the same angles keyed by axis, as engines "
                "take them (e.g. Unity's Quaternion.Euler(x, y, z))."
            ),
        ]
    ]


class YprOut(TypedDict):
    """Yaw, pitch and roll as the output preset defines them (`GET /v1/presets`)."""

    yaw: float
    pitch: float
    roll: float
    gimbal_lock: Annotated[
        bool,
        Field(description="Pitch is within 1e-7 rad of ±90°: only yaw ± roll is determined; "
              "roll is then 0."),
    ]  # fmt: skip


class AxisAngleOut(TypedDict):
    axis: Annotated[Floats3, Field(description="Unit axis; (1, 0, 0) for identity.")]
    angle: Annotated[float, Field(description="In [0, π] (or [0, 180] in degrees).")]


class DavenportOut(TypedDict):
    axes: Annotated[
        Matrix3Out, Field(description="The request's axes, unit length, in the output's axes.")
    ]
    frame: EulerFrame
    angles: Annotated[
        Floats3, Field(description="In axis order, each in [−π, π) (scipy's as_davenport).")
    ]
    gimbal_lock: Annotated[
        bool,
        Field(
            description="The middle turn is within 1e-7 rad of its singular values; the third "
            "angle is then set to 0."
        ),
    ]


class RotationOut(TypedDict, total=False):
    """A rotation in the forms requested by ``to``."""

    quaternion: QuaternionOut
    matrix: Annotated[Matrix3Out, Field(description="In the response's `vectors` convention.")]
    cardan: CardanOut
    euler: EulerOut
    axis_angle: AxisAngleOut
    rotation_vector: Floats3
    ypr: YprOut
    mrp: Annotated[
        Floats3,
        Field(description="Modified Rodrigues parameters, axis · tan(angle/4), |p| <= 1."),
    ]
    davenport: DavenportOut


class EulerSpecOut(TypedDict):
    sequence: EulerSequence
    frame: EulerFrame


class ConventionsOut(TypedDict):
    """The conventions this response was computed in."""

    preset: Preset
    vectors: Vectors
    handedness: Handedness
    output_handedness: Handedness
    unit: Unit
    euler: EulerSpecOut
    output_preset: Preset
    axes: Annotated[str, Field(description="The inputs' axis system.")]
    output_axes: Annotated[str, Field(description="The outputs' axis system.")]
    output_vectors: Vectors
    output_unit: Unit
    input_euler: Annotated[
        EulerSpecOut, Field(description="Read for Euler inputs that omit sequence or frame.")
    ]


class HealthResponse(BaseModel):
    status: Literal["ok"]


# --- errors -----------------------------------------------------------------------------------


class ProblemItem(BaseModel):
    loc: list[str | int] = Field(description="JSON path of the offending value, from 'body'.")
    msg: str
    type: str


class Problem(BaseModel):
    """RFC 9457 problem details."""

    type: str = Field(
        description="URI reference naming the problem type, e.g. /problems/zero-norm."
    )
    title: str
    status: int
    detail: str
    instance: str = Field(description="The request path.")
    errors: list[ProblemItem]


class ProblemType(BaseModel):
    type: str
    status: int
    title: str
    description: str
