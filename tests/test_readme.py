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
        # binary examples: test_binary_example below; pictures (-o): tests/api/test_svg.py
        if m and "--data-binary" not in line and " -o " not in line:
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


# --- the Python client's and the `rotation` command's examples ----------------------------

#: a command line of a `rotation` session: the command, perhaps fed by echo
SHELL = re.compile(r"^\$ (echo '[^']*' \| )?rotation ")
NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def same_text(lines: list[str], expected: list[str]) -> bool:
    """Equal lines, except that numbers may differ by 1e-12 (JSON lines: as in ``close``)."""
    if len(lines) != len(expected):
        return False
    for line, want in zip(lines, expected, strict=True):
        if want.startswith('{"'):  # a JSON answer
            try:
                if not close(json.loads(line), json.loads(want)):
                    return False
            except ValueError:
                return False
            continue
        numbers, wanted = NUMBER.findall(line), NUMBER.findall(want)
        if NUMBER.sub("#", line) != NUMBER.sub("#", want) or len(numbers) != len(wanted):
            return False
        if any(abs(float(a) - float(b)) > 1e-12 for a, b in zip(numbers, wanted, strict=True)):
            return False
    return True


def fenced(language: str) -> list[tuple[int, list[str]]]:
    """(line number, lines) of every fenced block of ``language``."""
    blocks: list[tuple[int, list[str]]] = []
    current: list[str] | None = None
    start = 0
    for n, line in enumerate(README.read_text().splitlines()):
        if current is None and line == f"```{language}":
            current, start = [], n
        elif current is not None and line.startswith("```"):
            blocks.append((start, current))
            current = None
        elif current is not None:
            current.append(line)
    return blocks


def python_examples() -> list[tuple[str, list[str]]]:
    """Each ```python block and the ```text block after it (what it prints)."""
    outputs = dict(fenced("text"))
    found = []
    for start, code in fenced("python"):
        after = [n for n in outputs if n > start]
        assert after, f"README line {start + 1}: a python example without its output"
        found.append(("\n".join(code), outputs[min(after)]))
    return found


def run_python_example(python: str, code: str, base: str, cwd: Path) -> list[str]:
    """``code`` run by ``python`` against the server at ``base`` (the README's address
    replaced); its stdout lines."""
    script = code.replace("http://127.0.0.1:8000", base)
    run = subprocess.run([python, "-c", script], cwd=cwd, capture_output=True, text=True,
                         timeout=120)  # fmt: skip
    assert run.returncode == 0, run.stderr
    return run.stdout.splitlines()


def test_python_examples_run_for_real(tmp_path: Path) -> None:
    examples = python_examples()
    assert len(examples) >= 2
    with serve(workers="1") as server:
        for code, expected in examples:
            lines = run_python_example(sys.executable, code, server.base, tmp_path)
            assert same_text(lines, expected), (lines, expected)


def test_shell_examples_run_for_real(tmp_path: Path) -> None:
    """The README's `rotation` sessions, run by bash against a real server (stdout and stderr
    together, as a terminal shows them): the same output."""
    blocks = [b for _, b in fenced("console") if b and all(
        SHELL.match(line) for line in b if line.startswith("$ "))]  # fmt: skip
    assert blocks
    env = {"PATH": f"{Path(sys.executable).parent}:/usr/bin:/bin"}
    with serve(workers="1") as server:
        for block in blocks:
            commands = [line[2:] for line in block if line.startswith("$ ")]
            expected = [line for line in block if not line.startswith("$ ")]
            run = subprocess.run(["bash", "-c", "\n".join(commands)], cwd=tmp_path,
                                 env={**env, "ROTATION_URL": server.base}, stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True, timeout=120)  # fmt: skip
            lines = run.stdout.splitlines()
            assert same_text(lines, expected), (lines, expected)
