"""The pages a browser opens: the API documentation (``/docs``, ``/redoc``) and the playground.

Every script, style sheet, font and image these pages load is served by the service itself,
from ``service/static`` (the npm builds of Swagger UI, ReDoc and three.js, vendored with their
licenses by ``service/static/update_vendor.py``), so they render on a machine without internet
access. FastAPI's own docs routes load Swagger UI from a CDN; they are switched off in
``create_app`` and replaced here by the same pages (FastAPI's ``get_swagger_ui_html`` and
``get_redoc_html``, its documented way to self-host the assets) pointing at our copies.

Each page is sent with a Content-Security-Policy that allows requests to this origin only, so
the browser itself refuses anything a bundle might try to fetch from elsewhere (a logo, a font,
a validator badge). Inline scripts are allowed by their SHA-256 hash, not wholesale.
"""

from __future__ import annotations

import base64
import hashlib
import re
from pathlib import Path

from fastapi import FastAPI, Request
from fastapi.openapi.docs import (
    get_redoc_html,
    get_swagger_ui_html,
    get_swagger_ui_oauth2_redirect_html,
)
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from fastapi.staticfiles import StaticFiles

from ..config import Settings

STATIC = Path(__file__).resolve().parent.parent / "static"
PREFIX = "/static"
#: folders of ``STATIC`` served (at PREFIX/<folder>) for the docs and for the playground
DOCS_ASSETS = ("vendor/swagger-ui-dist", "vendor/redoc")
PLAYGROUND_ASSETS = ("playground", "vendor/three")
DOCS_PAGES = ("/docs", "/docs/oauth2-redirect", "/redoc")
PLAYGROUND_PAGES = ("/playground", "/")


def asset_paths(folders: tuple[str, ...]) -> frozenset[str]:
    """The URL path of every file in ``folders``: exact paths, so that the API-key check can
    let exactly these through (no prefix, no path tricks)."""
    return frozenset(
        f"{PREFIX}/{folder}/{path.name}"
        for folder in folders
        for path in (STATIC / folder).iterdir()
        if path.is_file()
    )


#: Everything this module serves: reachable without an API key (a browser cannot send one to
#: load a page; the pages hold no data, and the API calls they make still need a key).
OPEN_PATHS = frozenset(
    {*DOCS_PAGES, *PLAYGROUND_PAGES, *asset_paths(DOCS_ASSETS), *asset_paths(PLAYGROUND_ASSETS)}
)

_INLINE_SCRIPT = re.compile(r"<script(?![^>]*\bsrc=)[^>]*>(.*?)</script>", re.DOTALL)


def content_security_policy(html: str) -> str:
    """Requests to this origin only; inline scripts only those of ``html``, by hash. ReDoc
    runs its search index in a worker made from a blob: URL, and the bundles' styles and icons
    are inline styles and data: URLs."""
    hashes = " ".join(
        "'sha256-" + base64.b64encode(hashlib.sha256(s.encode()).digest()).decode() + "'"
        for s in _INLINE_SCRIPT.findall(html)
    )
    return (
        f"default-src 'self'; script-src 'self' {hashes}; style-src 'self' 'unsafe-inline'; "
        "img-src 'self' data: blob:; font-src 'self' data:; worker-src 'self' blob:; "
        "connect-src 'self'; object-src 'none'; base-uri 'self'; frame-ancestors 'self'; "
        "form-action 'self'"
    )


def page(html: str) -> HTMLResponse:
    return HTMLResponse(
        html,
        headers={
            "Content-Security-Policy": content_security_policy(html),
            "X-Content-Type-Options": "nosniff",
            "Referrer-Policy": "no-referrer",
        },
    )


def _root(request: Request) -> str:
    root: str = request.scope.get("root_path", "").rstrip("/")
    return root


def install(app: FastAPI, settings: Settings) -> None:
    """Add the pages and their assets that ``settings`` enable, after every other route."""
    if settings.docs_enabled:
        _install_docs(app)
    if settings.playground_enabled:
        _install_playground(app)
    if settings.playground_enabled or settings.docs_enabled:
        start = "/playground" if settings.playground_enabled else "/docs"

        async def home(request: Request) -> Response:
            return RedirectResponse(_root(request) + start)

        app.add_route("/", home, include_in_schema=False)


def _mount(app: FastAPI, folders: tuple[str, ...]) -> None:
    for folder in folders:
        app.mount(f"{PREFIX}/{folder}", StaticFiles(directory=STATIC / folder), name=folder)


def _install_docs(app: FastAPI) -> None:
    swagger = f"{PREFIX}/vendor/swagger-ui-dist"
    redoc = f"{PREFIX}/vendor/redoc"
    assert app.openapi_url is not None

    async def swagger_ui(request: Request) -> Response:
        root = _root(request)
        html = get_swagger_ui_html(
            openapi_url=root + app.openapi_url,  # type: ignore[operator]
            title=f"{app.title} - Swagger UI",
            oauth2_redirect_url=root + "/docs/oauth2-redirect",
            swagger_js_url=root + f"{swagger}/swagger-ui-bundle.js",
            swagger_css_url=root + f"{swagger}/swagger-ui.css",
            swagger_favicon_url=root + f"{swagger}/favicon-32x32.png",
            # no "valid" badge: it would send the schema to validator.swagger.io
            swagger_ui_parameters={"validatorUrl": None},
        )
        return page(bytes(html.body).decode())

    async def oauth2_redirect(request: Request) -> Response:
        return page(bytes(get_swagger_ui_oauth2_redirect_html().body).decode())

    async def redoc_ui(request: Request) -> Response:
        root = _root(request)
        html = get_redoc_html(
            openapi_url=root + app.openapi_url,  # type: ignore[operator]
            title=f"{app.title} - ReDoc",
            redoc_js_url=root + f"{redoc}/redoc.standalone.js",
            redoc_favicon_url=root + f"{swagger}/favicon-32x32.png",
            with_google_fonts=False,  # ReDoc falls back to the system's sans-serif fonts
        )
        return page(bytes(html.body).decode())

    app.add_route("/docs", swagger_ui, include_in_schema=False)
    app.add_route("/docs/oauth2-redirect", oauth2_redirect, include_in_schema=False)
    app.add_route("/redoc", redoc_ui, include_in_schema=False)
    _mount(app, DOCS_ASSETS)


def _install_playground(app: FastAPI) -> None:
    html = (STATIC / "playground.html").read_text()

    async def playground(request: Request) -> Response:
        return page(html)

    app.add_route("/playground", playground, include_in_schema=False)
    _mount(app, PLAYGROUND_ASSETS)
