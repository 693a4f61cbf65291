"""Schemathesis against a real uvicorn server on loopback: all checks, fixed seed, >= 100
examples per operation, zero failures allowed."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from ..servers import serve

HERE = Path(__file__).resolve().parent
CLI = Path(sys.executable).with_name("schemathesis")


def test_schema_fuzzing_finds_nothing() -> None:
    with serve() as server:
        env = {**os.environ, "SCHEMATHESIS_HOOKS": "tests.fuzz.hooks", "NO_COLOR": "1"}
        run = subprocess.run(
            [str(CLI), "--config-file", str(HERE / "schemathesis.toml"), "run",
             f"{server.base}/openapi.json", "--checks", "all", "--max-examples", "100",
             "--phases", "examples,coverage,fuzzing,stateful", "--request-timeout", "10"],
            env=env, cwd=HERE.parents[1], capture_output=True, text=True, timeout=900,
        )  # fmt: skip
        assert server.process.poll() is None, "the server died during fuzzing"
    summary = run.stdout[-6000:]
    assert run.returncode == 0, summary + run.stderr[-2000:]
    assert "Tested:" in run.stdout, summary
