"""The core is a NumPy library that loads no web framework; the service never loads scipy."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WEB = {
    "fastapi",
    "pydantic",
    "pydantic_core",
    "pydantic_settings",
    "starlette",
    "uvicorn",
    "orjson",
}


def loaded_top_level_modules(statement: str) -> set[str]:
    code = f"import sys; {statement}; print(' '.join({{m.split('.')[0] for m in sys.modules}}))"
    run = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True,
                         cwd=ROOT)  # fmt: skip
    out = run
    return set(out.stdout.split())


def test_core_imports_no_web_stack() -> None:
    loaded = loaded_top_level_modules("import service.core")
    assert "numpy" in loaded
    assert not loaded & (WEB | {"scipy"}), loaded & (WEB | {"scipy"})


def test_service_does_not_load_scipy() -> None:
    assert "scipy" not in loaded_top_level_modules("import service.main")


def test_console_script_module_loads_no_numpy() -> None:
    """service.server sets the BLAS thread variables, which NumPy reads once on first import."""
    assert "numpy" not in loaded_top_level_modules("import service.server")


def test_core_sources_import_only_numpy_and_stdlib() -> None:
    allowed = {"numpy", "__future__", "typing", "dataclasses", "collections", "functools", "math",
               "itertools"}  # fmt: skip
    for path in (ROOT / "service" / "core").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [a.name.split(".")[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module.split(".")[0]]
            else:
                continue
            assert set(names) <= allowed, (path.name, names)


def test_the_web_layer_uses_only_the_cores_public_surface() -> None:
    """service.core declares __all__; service.api imports nothing else from it (no private
    module, no name that is not exported)."""
    import service.core as core

    public = set(core.__all__)
    assert all(hasattr(core, name) for name in public)
    modules = {n for n in public if isinstance(getattr(core, n), type(core))}
    for path in (ROOT / "service" / "api").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.ImportFrom) or not node.module:
                continue
            parts = node.module.split(".")
            if "core" not in parts:
                continue
            below = parts[parts.index("core") + 1 :]
            where = path.relative_to(ROOT)
            if below:  # from ...core.<module> import x
                assert below[0] in modules, (where, node.module)
            else:  # from ...core import x
                names = {a.name for a in node.names}
                assert names <= public, (where, names - public)
