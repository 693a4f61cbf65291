"""The ``rotation-service`` console script: uvicorn serving ``create_app`` with the settings.

This module must not import NumPy, directly or through ``service.main``, before the thread
variables below are set: OpenBLAS and OpenMP read them once, when NumPy is first imported. With
their default of one thread per CPU in every worker, large batches on 2 workers ran 4x slower
(the workers' BLAS threads fight over the same CPUs). Worker processes are spawned with this
process's environment, so they inherit the values. An explicit setting in the environment wins.
"""

from __future__ import annotations

import os
import shutil
import signal
import sys
import tempfile
from types import FrameType
from typing import Any

from .config import Settings, get_settings  # pydantic only: tests check that no NumPy loads

BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
for _name in BLAS_THREAD_VARIABLES:
    os.environ.setdefault(_name, "1")


def _exit_cleanly(signum: int, frame: FrameType | None) -> None:
    raise SystemExit(0)


def run() -> None:
    """Serve until SIGTERM or SIGINT.

    On SIGTERM uvicorn stops accepting connections, lets in-flight requests finish (for at most
    ``graceful_timeout`` seconds), then re-raises the signal to the handler that was installed
    before it. That handler is ours and exits with status 0, which is what process supervisors
    (Docker, Kubernetes) read as a clean stop; without it a single-worker server would die
    "killed by SIGTERM" (status -15, or 143 in a container).
    """
    import uvicorn

    signal.signal(signal.SIGTERM, _exit_cleanly)
    settings = get_settings()
    metrics_dir = None
    if settings.workers > 1 and "PROMETHEUS_MULTIPROC_DIR" not in os.environ:
        # Several processes: prometheus-client's multiprocess mode, read by every worker's
        # /metrics (see service.api.observability). Workers inherit the variable.
        metrics_dir = tempfile.mkdtemp(prefix="rotation-metrics-")
        os.environ["PROMETHEUS_MULTIPROC_DIR"] = metrics_dir
    try:
        _serve(uvicorn, settings)
    finally:
        if metrics_dir:
            del os.environ["PROMETHEUS_MULTIPROC_DIR"]
            shutil.rmtree(metrics_dir, ignore_errors=True)


def uvicorn_options(settings: Settings) -> dict[str, Any]:
    """What ``uvicorn.Config`` gets from the settings."""
    return {
        "app": "service.main:create_app",
        "factory": True,
        "host": settings.host,
        "port": settings.port,
        "workers": settings.workers,
        "log_level": settings.log_level,
        "timeout_keep_alive": settings.keep_alive_timeout,
        "limit_connection_max_age": settings.connection_max_age,
        "timeout_graceful_shutdown": settings.graceful_timeout,
        "limit_concurrency": settings.limit_concurrency,
        "proxy_headers": settings.proxy_headers,
        "forwarded_allow_ips": settings.forwarded_allow_ips,
        "access_log": False,  # ours (JSON, with request ids; ROTATION_ACCESS_LOG) replaces it
        "http": "service.shutdown:DrainingProtocol",  # SIGTERM without resets
    }


def _serve(uvicorn: Any, settings: Settings) -> None:
    """``uvicorn.run``, with the server and supervisor of :mod:`service.shutdown`."""
    from uvicorn.config import STARTUP_FAILURE

    from .shutdown import DrainingServer, Supervisor

    config = uvicorn.Config(**uvicorn_options(settings))
    if config.workers > 1:
        Supervisor(config, sockets=[config.bind_socket()]).run()
        return
    server = DrainingServer(config)
    server.run()
    if not server.started:
        sys.exit(STARTUP_FAILURE)
