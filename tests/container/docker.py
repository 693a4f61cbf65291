"""Docker helpers for the container tests (tests/container): the daemon and the image are
session fixtures in conftest.py, shared by the image test and the edge test."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared" / "container"
RUN = f"rotation-service-test-{os.getpid()}"


def docker(
    *args: str, check: bool = True, timeout: float = 120
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["docker", *args], check=check, capture_output=True, text=True, timeout=timeout
    )


def report(config: pytest.Config, line: str) -> None:
    """Print a measurement in the middle of the run (pytest would capture a plain print)."""
    capture, terminal = (
        config.pluginmanager.getplugin(p) for p in ("capturemanager", "terminalreporter")
    )
    with capture.global_and_fixture_disabled():
        terminal.write_line(f"container: {line}")


def dangling() -> set[str]:
    return set(docker("images", "--quiet", "--filter", "dangling=true").stdout.split())


def logs(name: str) -> str:
    out = docker("logs", name, check=False)
    return out.stdout + out.stderr


def standin_base() -> str:
    """The tag of the local stand-in for the python base image (built on first use)."""
    script = str(SHARED / "standin-base-image.sh")
    base = subprocess.run([script], check=True, capture_output=True, text=True, timeout=600)
    return base.stdout.strip()


def compose_command() -> list[str]:
    if docker("compose", "version", check=False).returncode == 0:
        return ["docker", "compose"]
    if shutil.which("docker-compose"):
        return ["docker-compose"]
    pytest.skip("neither `docker compose` nor docker-compose is installed (.ci/run installs it)")
