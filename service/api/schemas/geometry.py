"""Requests and responses of /v1/align, /v1/mean and /v1/random."""

from __future__ import annotations

from typing import Annotated, NotRequired

from pydantic import Field
from typing_extensions import TypedDict

from .common import (
    WHOLE,
    ConventionsOut,
    FastList,
    FiniteFloat,
    Matrix3Out,
    PointsIn,
    RotationIn,
    RotationOut,
    RotationRequest,
    _no_default,
)

Weight = Annotated[FiniteFloat, Field(ge=0)]
#: Seeds as numpy.random.default_rng takes them, up to the largest integer that every JSON
#: client holds exactly (JavaScript's numbers are float64; so is a JSON Schema's maximum).
MAX_SEED = 2**53 - 1


class AlignRequest(RotationRequest):
    source: PointsIn = Field(
        description="Vectors (x, y, z) in the input coordinates, none of zero length; their "
        "lengths weigh them too (normalise them to weigh directions only)."
    )
    target: PointsIn = Field(description="As many vectors, paired with `source`.")
    weights: FastList[Weight] = Field(
        default_factory=list,
        description="One non-negative weight per pair, not all zero (default: all 1).",
    )


class AlignResponse(TypedDict):
    rotation: RotationOut
    rssd: Annotated[
        float,
        Field(
            description="sqrt(Σ wᵢ |targetᵢ − R sourceᵢ|²), in the vectors' unit: how far the "
            "best fit leaves the pairs apart."
        ),
    ]
    sensitivity: NotRequired[
        Annotated[
            Matrix3Out,
            Field(
                description="With two or more pairs: scipy's sensitivity matrix, proportional "
                "to the covariance of the rotation's error as a rotation vector in the target "
                "(output) coordinates, in the request's angle unit squared per unit of "
                "measurement variance (multiply by the variance of the measurements)."
            ),
        ]
    ]
    conventions: ConventionsOut


class MeanRequest(RotationRequest):
    rotations: FastList[RotationIn] = Field(min_length=1)
    weights: FastList[Weight] = Field(
        default_factory=list,
        description="One non-negative weight per rotation, not all zero (default: all 1).",
    )


class MeanResponse(TypedDict):
    rotation: RotationOut
    conventions: ConventionsOut


class RandomRequest(RotationRequest):
    count: Annotated[int, Field(ge=1), WHOLE] = Field(description="How many rotations.")
    seed: Annotated[int, Field(ge=0, le=MAX_SEED), WHOLE] = Field(
        0,
        description="Seed of numpy.random.default_rng: the same seed gives the same rotations, "
        "scipy's Rotation.random(count, rng=numpy.random.default_rng(seed)) up to sign. "
        "Default: a fresh one from the operating system's entropy, returned in the answer.",
        json_schema_extra=_no_default,
    )


class RandomResponse(TypedDict):
    rotations: list[RotationOut]
    seed: Annotated[int, Field(description="The seed used (given or drawn): send it to repeat.")]
    conventions: ConventionsOut
