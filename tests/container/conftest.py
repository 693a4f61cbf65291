"""The Docker daemon and the service's image, once per test session (see docker.py)."""

from __future__ import annotations

import subprocess
import time
from collections.abc import Iterator

import pytest

from .docker import ROOT, RUN, SHARED, dangling, docker, report, standin_base


@pytest.fixture(scope="session")
def daemon() -> Iterator[None]:
    """A Docker daemon: the one running, else one started by ensure-docker.sh and stopped
    again at the end."""
    started = docker("info", check=False).returncode != 0
    if started:
        subprocess.run([str(SHARED / "ensure-docker.sh")], check=True, timeout=600)
    yield
    if started:
        subprocess.run([str(SHARED / "ensure-docker.sh"), "stop"], check=True, timeout=120)


@pytest.fixture(scope="session")
def image(daemon: None, pytestconfig: pytest.Config) -> Iterator[str]:
    """The service's image, built on the stand-in base; removed at the end."""
    tag = f"{RUN}:latest"
    before = dangling()
    started = time.monotonic()
    build_arg = f"BASE_IMAGE={standin_base()}"
    build = docker(
        "build", "--build-arg", build_arg, "-t", tag, str(ROOT), check=False, timeout=900
    )
    assert build.returncode == 0, build.stdout[-4000:] + build.stderr[-4000:]
    size = int(docker("image", "inspect", "--format", "{{.Size}}", tag).stdout)
    report(
        pytestconfig,
        f"built {tag} ({build_arg}) in {time.monotonic() - started:.0f} s, {size / 1e6:.0f} MB",
    )
    try:
        yield tag
    finally:
        docker("rmi", "--force", tag, check=False)
        leftovers = dangling() - before  # the build stage's untagged image
        if leftovers:
            docker("rmi", "--force", *leftovers, check=False)
