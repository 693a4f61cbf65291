"""`pip install ./client` in a fresh virtual environment: it installs, pulls in no server
dependency, ships its type information and console script, and the README's Python examples
then work verbatim against a live server (only its address replaced)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

from ..servers import Server
from ..test_readme import python_examples, run_python_example, same_text

CLIENT = Path(__file__).resolve().parents[2] / "client"
SERVER_ONLY = {"fastapi", "uvicorn", "pydantic", "pydantic-settings", "pydantic-core",
               "starlette", "orjson", "prometheus-client", "scipy"}  # fmt: skip


def test_pip_install_client_in_a_fresh_venv(tmp_path: Path, server: Server) -> None:
    # a copy, so that the build leaves nothing in the source tree
    ignore = shutil.ignore_patterns("build", "*.egg-info", "__pycache__")
    shutil.copytree(CLIENT, tmp_path / "client", ignore=ignore)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", venv], check=True, timeout=120)
    python, pip = venv / "bin" / "python", venv / "bin" / "pip"
    install = subprocess.run([pip, "install", "--quiet", "--disable-pip-version-check",
                              "./client"], cwd=tmp_path, capture_output=True, text=True,
                             timeout=600)  # fmt: skip
    assert install.returncode == 0, install.stderr

    freeze = subprocess.run([pip, "list", "--format=json"], capture_output=True, text=True,
                            check=True, timeout=120).stdout  # fmt: skip
    installed = {p["name"].lower().replace("_", "-") for p in json.loads(freeze)}
    assert {"rotation-client", "httpx", "numpy"} <= installed
    assert not installed & SERVER_ONLY, installed & SERVER_ONLY

    code = "import rotation_client; print(rotation_client.__file__)"
    where = subprocess.run([python, "-c", code], capture_output=True, text=True, check=True,
                           cwd=tmp_path, timeout=60).stdout.strip()  # fmt: skip
    package = Path(where).parent
    assert package.is_relative_to(venv) and (package / "py.typed").is_file()

    for code, expected in python_examples():
        assert same_text(run_python_example(str(python), code, server.base, tmp_path), expected)

    cli = subprocess.run([venv / "bin" / "rotation", "convert", "cardan", "0", "0", "1", "--to",
                          "quaternion"], env={"ROTATION_URL": server.base}, capture_output=True,
                         text=True, timeout=60)  # fmt: skip
    assert cli.returncode == 0, cli.stderr
    assert set(json.loads(cli.stdout)["rotation"]) == {"quaternion"}
