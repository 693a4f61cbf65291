"""The client is its own distribution: its sources import only the standard library, httpx and
NumPy, and importing it (CLI included) loads nothing of the service or its web stack."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "client" / "rotation_client"


def test_client_sources_import_only_stdlib_httpx_and_numpy() -> None:
    allowed = {"httpx", "numpy"} | set(sys.stdlib_module_names)
    for path in PACKAGE.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = {node.module.split(".")[0]}
            else:
                continue
            assert names <= allowed, (path.name, names - allowed)


def test_importing_the_client_loads_no_service_module() -> None:
    code = ("import sys, rotation_client, rotation_client.cli; "
            "print(' '.join({m.split('.')[0] for m in sys.modules}))")  # fmt: skip
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=PACKAGE.parent, timeout=60)  # fmt: skip
    loaded = set(run.stdout.split())
    assert {"httpx", "numpy"} <= loaded
    assert not loaded & {"service", "fastapi", "pydantic", "starlette", "uvicorn", "orjson"}
