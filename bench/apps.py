"""App factories for the HTTP benchmarks: the real app plus reference routes on the same stack."""

from __future__ import annotations

from typing import Any

import numpy as np
from fastapi import APIRouter, FastAPI, Request
from fastapi.responses import Response
from pydantic import BaseModel

from service.api.conventions import resolve
from service.api.routes.rotations import POINTS, QUATERNIONS
from service.api.routing import OperationRoute, serving
from service.api.schemas.rotations import ConvertRequest, RotateRequest
from service.main import create_app


class CardanPoints(BaseModel):
    """What a straightforward FastAPI service would declare for "rotate these points"."""

    angles: tuple[float, float, float]
    points: list[tuple[float, float, float]]


def _cardan_row_matrix(ax: float, ay: float, az: float) -> np.ndarray:
    """v' = v Rx Ry Rz (the service's default Cardan convention), written out with NumPy."""
    cx, sx, cy, sy, cz, sz = np.cos(ax), np.sin(ax), np.cos(ay), np.sin(ay), np.cos(az), np.sin(az)
    Rx = np.array([[1, 0, 0], [0, cx, sx], [0, -sx, cx]])
    Ry = np.array([[cy, 0, -sy], [0, 1, 0], [sy, 0, cy]])
    Rz = np.array([[cz, sz, 0], [-sz, cz, 0], [0, 0, 1]])
    result: np.ndarray = Rx @ Ry @ Rz
    return result


def with_references() -> FastAPI:
    """The service with two reference routes behind the same middleware:

    - ``GET /bench/hello``: the cheapest route through the stack;
    - ``POST /bench/post`` and ``POST /bench/echo``: a POST route that reads its body and
      answers nothing, or the body itself: what any POST costs on this stack (uvicorn reading
      a body, and writing a large answer), the ceiling for the operations' ratios;
    - ``POST /bench/reference/rotate``: the same work as /v1/rotate with Cardan angles, written
      the default FastAPI way (a ``def`` handler, so FastAPI runs it in its thread pool; pydantic
      lists; NumPy; a dict answered through FastAPI's default JSON response).
    """
    app = create_app()

    @app.get("/bench/hello", include_in_schema=False)
    async def hello() -> Response:
        return Response(b'{"hello":"world"}', media_type="application/json")

    @app.post("/bench/post", include_in_schema=False)
    async def post(request: Request) -> Response:
        await request.body()
        return Response(b'{"ok":true}', media_type="application/json")

    @app.post("/bench/echo", include_in_schema=False)
    async def echo(request: Request) -> Response:
        return Response(await request.body(), media_type="application/x-npy")

    @app.post("/bench/reference/rotate", include_in_schema=False)
    def reference_rotate(body: CardanPoints) -> dict[str, list[list[float]]]:
        R = _cardan_row_matrix(*body.angles)
        return {"points": (np.array(body.points) @ R).tolist()}

    # First in the route list, as /healthz is: routes are matched in order, and passing over
    # the service's included routers costs up to ~50 µs (FastAPI 0.167), which a control added
    # last would measure instead of what a POST itself costs.
    ours = [r for r in app.router.routes if getattr(r, "path", "").startswith("/bench/")]
    app.router.routes[:] = ours + [r for r in app.router.routes if r not in ours]
    return app


#: Operations that do no work, for :func:`with_no_ops`: served as /v1/convert and /v1/rotate
#: are (the same ``serving`` options), answering what they answer for the default conventions.
no_ops = APIRouter(prefix="/bench/no-op", route_class=OperationRoute)
_REQUEST = b'{"rotation": {"type": "mrp", "vector": [0, 0, 0]}}'
_ECHO = resolve(ConvertRequest.model_validate_json(_REQUEST)).echo()  # the default conventions
_ONE_QUATERNION = {"rotation": {"quaternion": {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}},
                   "conventions": _ECHO}  # fmt: skip


@no_ops.post("/convert", include_in_schema=False)
@serving(inline_max_bytes=16 * 1024, binary=QUATERNIONS)
def no_op_convert(body: ConvertRequest) -> Any:
    """/v1/convert's request parsed and checked as /v1/convert's is; a constant answer of the
    same size as /v1/convert's for one quaternion."""
    return _ONE_QUATERNION


@no_ops.post("/rotate", include_in_schema=False)
@serving(binary=POINTS)
def no_op_rotate(body: RotateRequest) -> Any:
    """/v1/rotate's request (a binary body too) parsed as /v1/rotate's is; the points answered
    as they came, with the conventions' header of the same size."""
    return {"points": np.asarray(body.points), "conventions": _ECHO}


def with_no_ops() -> FastAPI:
    """:func:`with_references`, with operations that do no work (:data:`no_ops`) on a router
    included just before the service's operations, where FastAPI matches them as it matches
    /v1/convert and /v1/rotate. What they cost, compared with /healthz, is the part of an
    operation's request that its work cannot reduce: FastAPI's routing of included routers and
    the operation route's reading, parsing, checking and answering. (The operations of this app
    pass over one more router than in the service's own.)"""
    app = with_references()
    app.include_router(no_ops)
    router = app.router.routes.pop()
    # after the first included router, the probe's
    probe = next(i for i, r in enumerate(app.router.routes) if type(r) is type(router))
    app.router.routes.insert(probe + 1, router)
    return app
