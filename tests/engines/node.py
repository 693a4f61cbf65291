"""Run the engines' JavaScript maths (three.js, Babylon.js) under node: tests/engines/oracle.mjs.

The packages are pinned by tests/engines/package-lock.json and installed by ``./dev`` (which
``./dev test`` and ``.ci/run`` run) with ``npm ci`` into ``$VENV/node``. Without ``node`` the
tests that need it are skipped, saying so; with node but without the packages they fail, since
that is a broken set-up, not a missing tool.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

HERE = Path(__file__).resolve().parent
MODULES = Path(sys.prefix) / "node" / "node_modules"


def run(engine: str, op: str, inputs: Any, points: Any, order: str = "XYZ") -> list[Any]:
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed: the three.js and Babylon.js oracles run under node")
    package = {"three": "three", "babylon": "@babylonjs/core"}[engine]
    assert (MODULES / package / "package.json").is_file(), (
        f"{package} is not installed in {MODULES}: run ./dev test, which installs the pinned "
        "engine packages with npm ci (tests/engines/package-lock.json)"
    )
    request = {"engine": engine, "op": op, "inputs": inputs, "points": points, "order": order}
    done = subprocess.run(
        [node, str(HERE / "oracle.mjs")],
        input=json.dumps(request),
        capture_output=True,
        text=True,
        timeout=60,
        env={"ENGINE_MODULES": str(MODULES), "PATH": str(Path(node).parent)},
    )
    assert done.returncode == 0, done.stderr[-2000:]
    answer: list[Any] = json.loads(done.stdout)
    return answer
