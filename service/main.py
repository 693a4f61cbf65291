"""Application factory (the ``rotation-service`` console script is in ``service.server``)."""

from __future__ import annotations

from fastapi import FastAPI
from fastapi.routing import APIRoute

from . import __version__
from .api import errors, middleware, observability, openapi
from .api.routes import interpolation, meta, motion, rotations, transforms
from .config import Settings, get_settings

DESCRIPTION = """
3D rotation maths over HTTP: convert between quaternions, matrices, Cardan/Euler angles,
axis-angle and rotation vectors; compose rotations; rotate points; build, split, apply and chain
4x4 transforms; interpolate rotations (slerp, keyframe timelines with a C2 spline).

Every request may state its conventions and every response echoes them: `vectors` (row, the
default: v' = v M; or column: v' = M v), `handedness` / `output_handedness` (left, the default,
or right; switching mirrors z), `unit` (rad, the default, or deg) and a `preset` (dxlib, directx,
opengl, scipy, ros). Quaternions are named (w, x, y, z), scalar first. Errors are RFC 9457
`application/problem+json`.
"""


def operation_id(route: APIRoute) -> str:
    """OpenAPI operation ids are the route names (``convert``, ``rigid_body``, ...)."""
    return route.name


def create_app(settings: Settings | None = None) -> FastAPI:
    """Build the ASGI application for ``settings`` (default: from the environment)."""
    settings = settings or get_settings()
    app = FastAPI(
        title="Rotation service",
        version=__version__,
        description=DESCRIPTION,
        docs_url="/docs" if settings.docs_enabled else None,
        openapi_url="/openapi.json" if settings.docs_enabled else None,
        redoc_url=None,
        generate_unique_id_function=operation_id,
        # No redirect to the path without its trailing slash: Starlette builds that Location from
        # the Host header, an open redirect (Host: evil.example). A 404 problem names the path.
        redirect_slashes=False,
    )
    app.state.settings = settings
    app.state.metrics = observability.Metrics()
    observability.configure_logging(settings)
    errors.install(app)
    middleware.install(app, settings)
    # Routes are matched in order, at a cost per route passed over: the probe first, then the
    # operations, then what is rarely asked for.
    app.include_router(meta.router)
    for family in (rotations, motion, transforms, interpolation):
        app.include_router(family.router)
    app.include_router(meta.late)
    if settings.metrics_enabled:
        app.include_router(observability.router)
    openapi.install(app)
    return app
