"""Every `curl` example in the README, re-run against the app: the printed output must be real."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from .servers import serve

README = Path(__file__).resolve().parents[1] / "README.md"
CALL = re.compile(r"^\$ curl -s http://127\.0\.0\.1:8000(?P<path>\S+)(?P<rest>.*)$")
DATA = re.compile(r"-d '(?P<data>[^']*)'")


def examples() -> list[tuple[str, str | None, str]]:
    lines = README.read_text().splitlines()
    found = []
    for n, line in enumerate(lines):
        m = CALL.match(line)
        if m and "--data-binary" not in line:  # binary examples: test_binary_example below
            d = DATA.search(m["rest"])
            found.append((m["path"], d["data"] if d else None, lines[n + 1]))
    return found


def close(a: Any, b: Any) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(close(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(close(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float | int) and isinstance(b, float | int) and not isinstance(a, bool):
        return abs(a - b) <= 1e-12
    return bool(a == b)


def test_readme_has_examples_of_every_operation() -> None:
    paths = {p for p, _, _ in examples()}
    assert paths >= {"/healthz", "/v1/convert", "/v1/rotate", "/v1/compose", "/v1/relative",
                     "/v1/trajectory", "/v1/motion", "/v1/integrate", "/v1/rigid-body",
                     "/v1/transform", "/v1/transform/decompose", "/v1/transform/apply",
                     "/v1/transform/compose", "/v1/transform/inverse", "/v1/slerp",
                     "/v1/keyframes", "/v1/inverse", "/v1/align", "/v1/mean",
                     "/v1/random"}  # fmt: skip


@pytest.mark.parametrize(("path", "data", "output"), examples())
def test_readme_example_output_is_real(
    client: TestClient, path: str, data: str | None, output: str
) -> None:
    if data is None:
        r = client.get(path)
    else:
        r = client.post(path, content=data, headers={"content-type": "application/json"})
    assert close(r.json(), json.loads(output)), r.text


def console_blocks() -> list[list[str]]:
    blocks: list[list[str]] = []
    current: list[str] | None = None
    for line in README.read_text().splitlines():
        if line.startswith("```console"):
            current = []
        elif line.startswith("```") and current is not None:
            blocks.append(current)
            current = None
        elif current is not None:
            current.append(line)
    return blocks


BINARY_BLOCKS = [b for b in console_blocks() if any("--data-binary" in line for line in b)]


def test_readme_has_binary_examples() -> None:
    paths = {m["path"] for b in BINARY_BLOCKS for m in map(CALL.match, b) if m}
    assert paths >= {"/v1/rotate", "/v1/convert"}


@pytest.mark.parametrize("block", BINARY_BLOCKS, ids=lambda b: str(len(b)))
def test_binary_example_runs_for_real(tmp_path: Path, block: list[str]) -> None:
    """A README binary session, run in a shell against a real server: same output."""
    commands = [line[2:] for line in block if line.startswith("$ ")]
    expected = [line for line in block if not line.startswith("$ ")]
    with serve() as server:
        script = "\n".join(commands).replace("http://127.0.0.1:8000", server.base)
        script = script.replace("python3 ", f"{sys.executable} ")
        run = subprocess.run(["bash", "-e", "-c", script], cwd=tmp_path, capture_output=True,
                             text=True, timeout=60)  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines() == expected
