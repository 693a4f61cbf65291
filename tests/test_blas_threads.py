"""Every worker runs NumPy with one BLAS/OpenMP thread: the console script's module sets the
variables before anything imports NumPy, and spawned workers inherit them."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from service.server import BLAS_THREAD_VARIABLES

from .servers import serve
from .test_config import AFFINITY

POOLS = "import json, threadpoolctl; print(json.dumps(threadpoolctl.threadpool_info()))"


def clean_env() -> dict[str, str]:
    """This environment without any BLAS thread setting, as a container or CI might start us."""
    return {k: v for k, v in os.environ.items() if k not in BLAS_THREAD_VARIABLES}


def thread_pools(statement: str, env: dict[str, str]) -> list[dict[str, object]]:
    code = f"{statement}; {POOLS}"
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True)
    pools: list[dict[str, object]] = json.loads(out.stdout)
    return pools


def test_entry_point_module_limits_blas_to_one_thread() -> None:
    pools = thread_pools("import service.server, service.main", clean_env())
    assert any(p["user_api"] == "blas" for p in pools), pools  # NumPy's OpenBLAS was found
    assert {p["internal_api"]: p["num_threads"] for p in pools} == {
        p["internal_api"]: 1 for p in pools
    }


@pytest.mark.skipif(AFFINITY < 2, reason="one CPU: OpenBLAS starts one thread anyway")
def test_without_the_entry_point_numpy_would_use_every_cpu() -> None:
    """The control: the check above would fail if the variables were set too late."""
    pools = thread_pools("import service.main, service.server", clean_env())
    assert max(int(str(p["num_threads"])) for p in pools) > 1


def children(pid: int) -> list[int]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def maps(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/maps").read_text()
    except OSError:  # gone meanwhile
        return ""


@pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="reads the workers' /proc")
def test_spawned_workers_load_openblas_with_one_thread() -> None:
    with serve(environ=clean_env(), workers="2") as server:
        proc = server.process
        deadline = time.monotonic() + 20
        while True:  # both workers import the app (and NumPy) on their own schedule
            # children: the 2 workers and multiprocessing's resource tracker
            workers = [c for c in children(proc.pid) if "openblas" in maps(c)]
            if len(workers) == 2:
                break
            assert time.monotonic() < deadline, f"only workers {workers} loaded OpenBLAS"
            time.sleep(0.2)
        for worker in workers:
            environ = Path(f"/proc/{worker}/environ").read_bytes().split(b"\0")
            for name in BLAS_THREAD_VARIABLES:
                assert f"{name}=1".encode() in environ, (worker, name)
