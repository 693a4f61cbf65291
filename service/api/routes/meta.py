"""Health and the documentation of problem types."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path

from ..errors import PROBLEM_TYPES, ApiError
from ..openapi import problem_response
from ..presets import PRESETS
from ..schemas.common import HealthResponse, ProblemType
from ..schemas.presets import PresetsResponse

router = APIRouter(tags=["service"])


@router.get(
    "/healthz",
    summary="Liveness and readiness",
    description='200 with `{"status": "ok"}` when the process can serve requests.',
    response_model=HealthResponse,
)
async def healthz() -> HealthResponse:
    return HealthResponse(status="ok")


#: Routes included after the operations (routes are matched in order, at a cost per route passed
#: over): HEAD /healthz, which some probes use (it answers like GET without a body; not listed
#: separately in OpenAPI), and the documentation of problem types (GET and HEAD).
late = APIRouter(tags=["service"])
late.add_api_route("/healthz", healthz, methods=["HEAD"], include_in_schema=False)


@late.get(
    "/problems/{code}",
    summary="Describe a problem type",
    description="The `type` of every error response is `/problems/<code>`; this explains it.",
    response_model=ProblemType,
    responses={404: problem_response(404), 422: problem_response(422)},
)
async def problem_type(
    code: Annotated[
        str, Path(description="A problem code.", json_schema_extra={"enum": sorted(PROBLEM_TYPES)})
    ],
) -> ProblemType:
    if code not in PROBLEM_TYPES:
        raise ApiError("not-found", f"no problem type {code!r}")
    status, title, description = PROBLEM_TYPES[code]
    return ProblemType(
        type=f"/problems/{code}", status=status, title=title, description=description
    )


PRESETS_DOC = """Every preset with all its fields: `axes` (what +x, +y, +z point to), `handedness`,
`vectors`, the Euler `sequence`/`frame` (used for Euler inputs that omit them and for the
`euler` output), the default `unit`, `ypr` where the engine names yaw/pitch/roll (each angle's
signed axis, in application order about the moving axes, the Euler angles they amount to, the
engine call and what a positive angle does), how the engine writes a quaternion, and the engine
API the preset mirrors.

**Conventions.** `preset` sets them for a request's inputs and, unless `output_preset` names
another, for its outputs; explicit fields (`axes`, `output_axes`, `vectors`, `output_vectors`,
`unit`, `output_unit`, `euler`) win. Quaternions and matrices need no sign changes between
engines beyond the change of axes (every engine's quaternion is Hamilton's): with `axes` and
`output_axes` from two presets, points become P v, rotations P R Pᵀ and quaternions
(w, det(P) P v), P being the signed permutation between the two systems.
"""

_PRESETS: PresetsResponse = {"presets": [p.describe() for p in PRESETS.values()]}


@late.get(
    "/v1/presets",
    tags=["conventions"],
    summary="The presets: each engine's conventions",
    description=PRESETS_DOC,
    response_model=PresetsResponse,
)
async def presets() -> PresetsResponse:
    return _PRESETS


late.add_api_route("/problems/{code}", problem_type, methods=["HEAD"], include_in_schema=False)
