"""Application factory (the ``rotation-service`` console script is in ``service.server``)."""

from __future__ import annotations

from fastapi import FastAPI
from fastapi.routing import APIRoute

from . import __version__
from .api import errors, middleware, observability, openapi, pages
from .api.routes import geometry, interpolation, meta, motion, rotations, transforms
from .config import Settings, get_settings

DESCRIPTION = """
3D rotation maths over HTTP: convert between quaternions, matrices, Cardan/Euler angles,
axis-angle, rotation vectors, modified Rodrigues parameters and Davenport angles; compose and
invert rotations and rotate points, one at a time or element by element; build, split, apply and
chain 4x4 transforms; interpolate rotations (slerp, keyframe timelines with a C2 spline); align
vector pairs, average rotations and draw random ones.

Every request may state its conventions and every response echoes them: `axes` /
`output_axes` (what +x, +y, +z point to, e.g. RUF, the default, RUB, RFU, FRU, FLU; or
`handedness` left/right as shorthand), `vectors` (row, the default: v' = v M; or column:
v' = M v), `unit` (rad, the default, or deg), and a `preset` and `output_preset` that set them
like an engine does (dxlib, directx, opengl, scipy, ros, unity, unreal, blender, godot, threejs,
gltf, babylon, opencv, ned; `GET /v1/presets`). Quaternions are named (w, x, y, z), scalar
first. Errors are RFC 9457 `application/problem+json`.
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
        docs_url=None,  # /docs and /redoc: api.pages, with assets served from here, not a CDN
        openapi_url="/openapi.json" if settings.docs_enabled else None,
        redoc_url=None,
        generate_unique_id_function=operation_id,
        # No redirect to the path without its trailing slash: Starlette builds that Location from
        # the Host header, an open redirect (Host: evil.example). A 404 problem names the path.
        redirect_slashes=False,
    )
    app.state.settings = settings
    app.state.metrics = observability.Metrics()
    observability.configure_logging()
    errors.install(app)
    middleware.install(app, settings)
    # Routes are matched in order, at a cost per route passed over: the probe first, then the
    # operations, then what is rarely asked for.
    app.include_router(meta.router)
    for family in (rotations, motion, transforms, interpolation, geometry):
        app.include_router(family.router)
    app.include_router(meta.late)
    pages.install(app, settings)
    if settings.metrics_enabled:
        app.include_router(observability.router)
    openapi.install(app)
    return app
