"""Application factory and the ``rotation-service`` console script."""

from __future__ import annotations

import signal
from types import FrameType

from fastapi import FastAPI

from . import __version__
from .api import errors, openapi
from .api.routes import interpolation, meta, rotations, transforms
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
    )
    app.state.settings = settings
    errors.install(app)
    app.include_router(meta.router)
    app.include_router(rotations.router, prefix="/v1")
    app.include_router(transforms.router)  # these routers carry their /v1 prefix
    app.include_router(interpolation.router)
    openapi.install(app)
    return app


def _exit_cleanly(signum: int, frame: FrameType | None) -> None:
    raise SystemExit(0)


def run() -> None:
    """Console script: serve with uvicorn using host, port, workers and log level from settings.

    On SIGTERM uvicorn stops accepting connections, lets in-flight requests finish, then
    re-raises the signal to the handler that was installed before it. That handler is ours and
    exits with status 0, which is what process supervisors (Docker, Kubernetes) read as a clean
    stop; without it a single-worker server would die "killed by SIGTERM" (status -15).
    """
    import uvicorn

    signal.signal(signal.SIGTERM, _exit_cleanly)
    settings = get_settings()
    uvicorn.run(
        "service.main:create_app",
        factory=True,
        host=settings.host,
        port=settings.port,
        workers=settings.workers,
        log_level=settings.log_level,
    )
