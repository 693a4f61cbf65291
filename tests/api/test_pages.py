"""The pages a browser opens (/docs, /redoc, /playground) and the assets they load: all served
by the service, none from another host, open without an API key like the docs, and removable.
(tests/browser renders them in a real Chromium.)"""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path
from urllib.parse import urljoin, urlsplit

import pytest
from fastapi.testclient import TestClient

from service.api import pages
from service.config import Settings
from service.main import create_app

ROOT = Path(__file__).resolve().parents[2]
STATIC = ROOT / "service" / "static"
KEY = "k" * 32
#: what a page loads: scripts, style sheets and icons, images
ASSET = re.compile(r"""<(?:script|link|img)\b[^>]*?\b(?:src|href)=["']([^"']+)["']""")
#: hosts that front-end bundles like to load things from
CDNS = ("cdn.jsdelivr.net", "unpkg.com", "fonts.googleapis.com", "fonts.gstatic.com",
        "cdn.redoc.ly", "cdnjs.cloudflare.com", "fastapi.tiangolo.com")  # fmt: skip


def referenced(html: str, base: str) -> list[str]:
    """The URLs a page loads (src/href and its import map), as paths on this server."""
    urls = ASSET.findall(html)
    importmap = re.search(r'<script type="importmap">(.*?)</script>', html, re.DOTALL)
    if importmap:
        urls += json.loads(importmap[1])["imports"].values()
    for url in urls:
        assert not url.startswith(("http:", "https:", "//")), url
    return [urlsplit(urljoin(f"http://testserver{base}", url)).path for url in urls]


@pytest.mark.parametrize("path", ["/docs", "/redoc", "/playground"])
def test_pages_load_only_assets_of_this_server(client: TestClient, path: str) -> None:
    r = client.get(path)
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/html")
    csp = r.headers["content-security-policy"]
    assert "default-src 'self'" in csp and "connect-src 'self'" in csp
    assets = referenced(r.text, path)
    assert assets
    for url in assets:
        if url.endswith("/"):  # an import map prefix
            continue
        asset = client.get(url)
        assert asset.status_code == 200, url
        assert asset.headers["content-type"].split(";")[0] in (
            "text/javascript", "text/css", "image/png", "image/svg+xml", "application/json",
        ), url  # fmt: skip


def test_the_docs_point_at_the_vendored_bundles(client: TestClient) -> None:
    docs = client.get("/docs").text
    assert "/static/vendor/swagger-ui-dist/swagger-ui-bundle.js" in docs
    assert '"validatorUrl": null' in docs  # no badge fetched from validator.swagger.io
    redoc = client.get("/redoc").text
    assert "/static/vendor/redoc/redoc.standalone.js" in redoc
    assert "fonts.googleapis" not in redoc


def test_no_served_file_names_a_cdn() -> None:
    """Nothing the pages load mentions a host that bundles fetch logos or fonts from (the one
    ReDoc had is patched out by update_vendor.py)."""
    served = [p for folder in (*pages.DOCS_ASSETS, *pages.PLAYGROUND_ASSETS)
              for p in (STATIC / folder).iterdir()] + [STATIC / "playground.html"]  # fmt: skip
    for path in served:
        if path.suffix in (".js", ".css", ".html"):
            text = path.read_text(errors="replace")
            assert not [cdn for cdn in CDNS if cdn in text], path


def test_inline_scripts_are_allowed_by_hash_only(client: TestClient) -> None:
    for path in ("/docs", "/playground"):
        csp = client.get(path).headers["content-security-policy"]
        script_src = next(d for d in csp.split(";") if d.strip().startswith("script-src"))
        assert "'sha256-" in script_src and "unsafe-inline" not in script_src


def test_root_redirects_to_the_playground(client: TestClient) -> None:
    r = client.get("/", follow_redirects=False)
    assert r.status_code == 307 and r.headers["location"] == "/playground"


def test_docs_switched_off_take_their_assets_with_them() -> None:
    with TestClient(create_app(Settings(docs_enabled=False))) as c:
        for path in ("/docs", "/redoc", "/openapi.json",
                     "/static/vendor/swagger-ui-dist/swagger-ui-bundle.js",
                     "/static/vendor/redoc/redoc.standalone.js"):  # fmt: skip
            assert c.get(path).status_code == 404, path
        assert c.get("/playground").status_code == 200
        assert c.get("/static/vendor/three/three.module.js").status_code == 200


def test_playground_switched_off() -> None:
    with TestClient(create_app(Settings(playground_enabled=False))) as c:
        assert c.get("/playground").status_code == 404
        assert c.get("/static/vendor/three/three.module.js").status_code == 404
        assert c.get("/", follow_redirects=False).headers["location"] == "/docs"
    with TestClient(create_app(Settings(playground_enabled=False, docs_enabled=False))) as c:
        assert c.get("/", follow_redirects=False).status_code == 404


def test_with_api_keys_the_pages_and_exactly_their_files_stay_open() -> None:
    with TestClient(create_app(Settings(api_keys=(KEY,)))) as c:
        for path in ("/docs", "/redoc", "/playground", "/openapi.json", *pages.OPEN_PATHS):
            assert c.get(path, follow_redirects=False).status_code in (200, 307), path
        for path in ("/static/vendor/three/missing.js", "/static/vendor/three/",
                     "/static/vendor/three/../../update_vendor.py", "/static/playground.html",
                     "/static/vendor/README.md"):  # fmt: skip
            assert c.get(path).status_code == 401, path
        assert c.post("/v1/convert", json={}).status_code == 401


def test_vendored_packages_are_the_pinned_versions_with_their_licenses() -> None:
    source = (STATIC / "update_vendor.py").read_text()
    pins = dict(re.findall(r'^    "([a-z-]+)": \(\n        "([0-9.]+)"', source, re.MULTILINE))
    assert set(pins) == {"swagger-ui-dist", "redoc", "three"}
    for name, version in pins.items():
        folder = STATIC / "vendor" / name
        assert json.loads((folder / "package.json").read_text())["version"] == version
        assert (folder / "LICENSE").stat().st_size > 500
        assert f"| `{name}` | {version} |" in (STATIC / "vendor" / "README.md").read_text()


def test_static_files_are_package_data() -> None:
    """Every file the pages serve is in the wheel (the Dockerfile installs the package)."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    globs = config["tool"]["setuptools"]["package-data"]["service"]
    packaged = {p for g in globs for p in (ROOT / "service").glob(g)}  # setuptools' globs
    for path in STATIC.rglob("*"):
        if path.is_file() and path.suffix != ".py":
            assert path in packaged, path
