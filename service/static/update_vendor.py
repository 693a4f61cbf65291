"""Re-vendor the front-end assets that the docs and the playground load, from the npm registry.

    python service/static/update_vendor.py      (or: ./dev vendor)

Each package is fetched at the version pinned below with ``npm pack`` (which checks the tarball
against the registry's integrity hash), and only the files listed are copied, with the package's
license and its package.json (which records the version), into ``service/static/vendor/<name>/``,
unchanged but for the few documented ``PATCHES``.
``vendor/README.md`` is rewritten with the versions and hashes. To upgrade, change a pin, run this,
and run the browser tests (``./dev test tests/browser``). Nothing here runs in the service.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

VENDOR = Path(__file__).resolve().parent / "vendor"

#: name -> (version, files in the package to copy; each lands flat in vendor/<name>/)
PACKAGES: dict[str, tuple[str, list[str]]] = {
    # Swagger UI for /docs
    "swagger-ui-dist": (
        "5.36.0",
        [
            "swagger-ui-bundle.js",
            "swagger-ui-bundle.js.LICENSE.txt",
            "swagger-ui.css",
            "favicon-32x32.png",
            "LICENSE",
            "NOTICE",
        ],
    ),
    # ReDoc for /redoc: the 2.x line (maintained; 3.0 is a rewrite that pulls in telemetry)
    "redoc": (
        "2.5.4",
        ["bundles/redoc.standalone.js", "bundles/redoc.standalone.js.LICENSE.txt", "LICENSE"],
    ),
    # three.js (WebGL) for /playground: the ES module build and the orbit controls
    "three": (
        "0.187.0",
        [
            "build/three.module.js",
            "build/three.core.js",
            "examples/jsm/controls/OrbitControls.js",
            "LICENSE",
        ],
    ),
}

#: (package, file, text, replacement, why): the only changes made to the packages' files. Each
#: text must occur exactly once, so that an upgrade that moves it stops this script.
PATCHES = [
    (
        "redoc",
        "redoc.standalone.js",
        'src:"https://cdn.redoc.ly/redoc/logo-mini.svg"',
        'src:"data:image/svg+xml,%3Csvg xmlns=%22http://www.w3.org/2000/svg%22/%3E"',
        "the sidebar's Redocly logo is loaded from Redocly's CDN; an empty image instead (the "
        '"API docs by Redocly" link stays)',
    ),
]


def pack(name: str, version: str, into: Path) -> tuple[Path, str]:
    """The npm tarball of ``name@version`` in ``into``, and its integrity hash."""
    out = subprocess.run(
        ["npm", "pack", "--json", "--pack-destination", str(into), f"{name}@{version}"],
        check=True, capture_output=True, text=True,
    )  # fmt: skip
    info = json.loads(out.stdout)[0]
    if info["version"] != version:
        raise SystemExit(f"{name}: npm gave {info['version']}, not {version}")
    return into / info["filename"], info["integrity"]


def vendor(name: str, version: str, files: list[str], work: Path) -> str:
    tarball, integrity = pack(name, version, work)
    target = VENDOR / name
    for old in target.glob("*"):
        old.unlink()
    target.mkdir(parents=True, exist_ok=True)
    with tarfile.open(tarball) as archive:
        for path in [*files, "package.json"]:
            member = archive.extractfile(f"package/{path}")
            if member is None:
                raise SystemExit(f"{name}@{version} has no {path}")
            (target / Path(path).name).write_bytes(member.read())
    for package, file, text, replacement, _ in PATCHES:
        if package == name:
            content = (target / file).read_text()
            if content.count(text) != 1:
                raise SystemExit(f"{name}@{version}: {file} does not hold {text!r} exactly once")
            (target / file).write_text(content.replace(text, replacement))
    return integrity


def main() -> None:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, (version, files) in PACKAGES.items():
            integrity = vendor(name, version, files, Path(tmp))
            rows.append(f"| `{name}` | {version} | `{integrity}` |")
            print(f"vendored {name}@{version}", file=sys.stderr)
    (VENDOR / "README.md").write_text(
        "# Vendored front-end assets\n\n"
        "Copied from the npm registry by `service/static/update_vendor.py` (do not\n"
        "edit by hand: change the pins there and re-run it). Each folder holds the package's\n"
        "license and its `package.json`.\n\n"
        "| Package | Version | npm integrity |\n| --- | --- | --- |\n" + "\n".join(rows) + "\n"
        "\nChanged on the way (`PATCHES` there), so that no page loads anything from another host:"
        "\n\n" + "".join(f"- `{p}/{f}`: {why}.\n" for p, f, _, _, why in PATCHES)
    )


if __name__ == "__main__":
    main()
