"""Health and the documentation of problem types."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path

from ..errors import PROBLEM_TYPES, ApiError
from ..openapi import problem_response
from ..schemas.common import HealthResponse, ProblemType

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


late.add_api_route("/problems/{code}", problem_type, methods=["HEAD"], include_in_schema=False)
