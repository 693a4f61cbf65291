"""Models shared by every family of operations: rotations in and out, conventions, problems.

Requests are strict: unknown fields are rejected, numbers must be finite JSON numbers (no NaN,
Infinity, booleans or numeric strings), and rotations are a union tagged by ``type``. Optional
request fields have defaults, never ``null``; which ones a client set is read from
``model_fields_set`` (so a preset can fill in the rest). Responses never contain ``null``: a
field that was not asked for is left out.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, PrivateAttr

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

EulerSequence = Literal[
    "xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"
]  # fmt: skip
EulerFrame = Literal["extrinsic", "intrinsic"]
Vectors = Literal["row", "column"]
Handedness = Literal["left", "right"]
Unit = Literal["rad", "deg"]
Preset = Literal["dxlib", "directx", "opengl", "scipy", "ros"]
OutputForm = Literal["quaternion", "matrix", "cardan", "euler", "axis_angle", "rotation_vector"]
OUTPUT_FORMS: tuple[OutputForm, ...] = (
    "quaternion",
    "matrix",
    "cardan",
    "euler",
    "axis_angle",
    "rotation_vector",
)
CompositionFrame = Literal["world", "body"]


def _no_default(schema: dict[str, Any]) -> None:
    """Drop ``default`` from a field's schema where the real default comes from the preset."""
    schema.pop("default", None)


class Strict(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid")


# --- rotations (input) ------------------------------------------------------------------------


class CardanIn(Strict):
    """Cardan angles: X, then Y, then Z, about the fixed axes (v' = v Rx Ry Rz in row form)."""

    type: Literal["cardan"]
    angles: Vec3 = Field(description="(θx, θy, θz) in the request's unit.")


class EulerIn(Strict):
    """Euler angles of any of the 12 sequences, extrinsic (fixed axes) or intrinsic (moving)."""

    type: Literal["euler"]
    sequence: EulerSequence = Field(description="Three lowercase axes, e.g. 'zxy' or 'zxz'.")
    frame: EulerFrame = Field(
        description="'extrinsic': about the fixed world axes; 'intrinsic': about the body axes."
    )
    angles: Vec3 = Field(description="Angles in sequence order, in the request's unit.")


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


RotationIn = Annotated[
    CardanIn | EulerIn | AxisAngleIn | RotationVectorIn | QuaternionIn | MatrixIn,
    Field(discriminator="type"),
]


# --- conventions ------------------------------------------------------------------------------


class EulerSpec(Strict):
    """Which Euler angles to output."""

    sequence: EulerSequence
    frame: EulerFrame


class ConventionsIn(Strict):
    """Request-level conventions. Unset fields come from ``preset``; set ones override it."""

    # Arrays that arrived as binary bodies instead of JSON fields (see api/operations.py).
    _arrays: dict[str, Any] = PrivateAttr(default_factory=dict)

    preset: Preset = Field(
        "dxlib",
        description="dxlib (default): row vectors, left-handed, Euler xyz extrinsic. directx: "
        "row, left, Euler zxy extrinsic (DirectXMath roll-pitch-yaw). opengl: column, right, "
        "xyz extrinsic. scipy: column, right, xyz extrinsic. ros: column, right, xyz extrinsic "
        "(roll-pitch-yaw).",
    )
    vectors: Vectors = Field(
        "row",
        description="How matrices are written: 'row' (v' = v M) or 'column' (v' = M v). "
        "Default from the preset.",
        json_schema_extra=_no_default,
    )
    handedness: Handedness = Field(
        "left",
        description="Coordinate system of the inputs. Default from the preset.",
        json_schema_extra=_no_default,
    )
    output_handedness: Handedness = Field(
        "left",
        description="Coordinate system of the outputs; differing from the input mirrors z. "
        "Default: the input handedness.",
        json_schema_extra=_no_default,
    )
    unit: Unit = Field("rad", description="Unit of every angle in the request and response.")
    # default_factory, not a default: pydantic deep-copies a mutable default for every request
    euler: EulerSpec = Field(
        default_factory=lambda: EulerSpec(sequence="xyz", frame="extrinsic"),
        description="Sequence and frame of the 'euler' output. Default from the preset.",
        json_schema_extra=_no_default,
    )


class RotationRequest(ConventionsIn):
    """A request whose answer contains rotations."""

    to: list[OutputForm] = Field(
        default_factory=lambda: list(OUTPUT_FORMS),
        min_length=1,
        description="Output forms to include (default: all).",
    )


# --- outputs ----------------------------------------------------------------------------------


class QuaternionOut(BaseModel):
    """Unit quaternion, canonical sign (w >= 0)."""

    w: float
    x: float
    y: float
    z: float


class CardanOut(BaseModel):
    angles: tuple[float, float, float] = Field(description="(θx, θy, θz): X, then Y, then Z.")
    gimbal_lock: bool = Field(
        description="θy is within 1e-7 rad of ±90°: only θx ± θz is determined; θz is set to 0."
    )


class EulerOut(BaseModel):
    sequence: EulerSequence
    frame: EulerFrame
    angles: tuple[float, float, float]
    gimbal_lock: bool = Field(
        description="The middle angle is within 1e-7 rad of its singular value; the third "
        "angle is then set to 0."
    )


class AxisAngleOut(BaseModel):
    axis: tuple[float, float, float] = Field(description="Unit axis; (1, 0, 0) for identity.")
    angle: float = Field(description="In [0, π] (or [0, 180] in degrees).")


class RotationOut(BaseModel):
    """A rotation in the forms requested by ``to``."""

    quaternion: QuaternionOut | None = None
    matrix: (
        tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]
        | None
    ) = Field(None, description="In the response's `vectors` convention.")
    cardan: CardanOut | None = None
    euler: EulerOut | None = None
    axis_angle: AxisAngleOut | None = None
    rotation_vector: tuple[float, float, float] | None = None


class ConventionsOut(BaseModel):
    """The conventions this response was computed in."""

    preset: Preset
    vectors: Vectors
    handedness: Handedness
    output_handedness: Handedness
    unit: Unit
    euler: EulerSpec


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
