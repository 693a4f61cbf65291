"""Server settings: CPU detection for the default worker count, environment variables, and what
the console script hands to uvicorn."""

from __future__ import annotations

import os
import signal
from pathlib import Path
from typing import Any

import pytest
import uvicorn

from service import server
from service.config import MAX_WORKERS, Settings, available_cpus, get_settings

AFFINITY = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def cgroup(tmp_path: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    return tmp_path


@pytest.mark.parametrize(
    ("files", "expected"),
    [
        ({}, AFFINITY),  # no cgroup files: the affinity mask decides
        ({"cpu.max": "max 100000\n"}, AFFINITY),  # v2, unlimited
        ({"cpu.max": "100000 100000\n"}, 1),  # v2, --cpus 1
        ({"cpu.max": "150000 100000\n"}, 1),  # 1.5 CPUs: rounded down, no throttled second worker
        ({"cpu.max": "50000 100000\n"}, 1),  # half a CPU still gets one worker
        ({"cpu.max": "6400000 100000\n"}, AFFINITY),  # a quota above the affinity does not add
        ({"cpu/cpu.cfs_quota_us": "-1\n", "cpu/cpu.cfs_period_us": "100000\n"}, AFFINITY),  # v1
        ({"cpu/cpu.cfs_quota_us": "100000\n", "cpu/cpu.cfs_period_us": "100000\n"}, 1),
        ({"cpu.max": "garbage\n"}, AFFINITY),
    ],
)
def test_available_cpus_caps_affinity_by_cgroup_quota(
    tmp_path: Path, files: dict[str, str], expected: int
) -> None:
    assert available_cpus(cgroup(tmp_path, files)) == expected


def test_workers_default_to_available_cpus(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ROTATION_WORKERS", raising=False)
    assert Settings().workers == min(available_cpus(), MAX_WORKERS)
    monkeypatch.setenv("ROTATION_WORKERS", "3")
    assert Settings().workers == 3


def test_server_settings_from_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    for name, value in {
        "KEEP_ALIVE_TIMEOUT": "75",
        "CONNECTION_MAX_AGE": "300",
        "GRACEFUL_TIMEOUT": "20",
        "LIMIT_CONCURRENCY": "100",
        "PROXY_HEADERS": "false",
        "FORWARDED_ALLOW_IPS": "10.0.0.0/8,*",
    }.items():
        monkeypatch.setenv(f"ROTATION_{name}", value)
    s = Settings()
    assert (s.keep_alive_timeout, s.connection_max_age, s.graceful_timeout) == (75, 300, 20)
    assert (s.limit_concurrency, s.proxy_headers, s.forwarded_allow_ips) == (
        100,
        False,
        "10.0.0.0/8,*",
    )


def test_server_settings_defaults() -> None:
    s = Settings()
    assert (s.keep_alive_timeout, s.connection_max_age, s.graceful_timeout) == (5, None, 8)
    assert (s.limit_concurrency, s.proxy_headers) == (None, True)


@pytest.mark.parametrize(
    ("name", "value"),
    [("WORKERS", "0"), ("WORKERS", "65"), ("GRACEFUL_TIMEOUT", "0"), ("LIMIT_CONCURRENCY", "0")],
)
def test_server_settings_are_validated(
    monkeypatch: pytest.MonkeyPatch, name: str, value: str
) -> None:
    monkeypatch.setenv(f"ROTATION_{name}", value)
    with pytest.raises(ValueError, match=name.lower()):
        Settings()


def test_run_hands_every_server_setting_to_uvicorn(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[dict[str, Any]] = []

    class FakeConfig:
        def __init__(self, **kwargs: Any) -> None:
            metrics_dir = os.environ["PROMETHEUS_MULTIPROC_DIR"]  # set for several workers
            assert Path(metrics_dir).is_dir()
            calls.append(kwargs)
            raise SystemExit(0)  # stop before a socket is bound

    monkeypatch.setattr(uvicorn, "Config", FakeConfig)
    environment = {
        "HOST": "127.0.0.1",
        "PORT": "9123",
        "WORKERS": "2",
        "KEEP_ALIVE_TIMEOUT": "61",
        "GRACEFUL_TIMEOUT": "21",
        "LIMIT_CONCURRENCY": "50",
        "CONNECTION_MAX_AGE": "120",
        "FORWARDED_ALLOW_IPS": "*",
    }
    for name, value in environment.items():
        monkeypatch.setenv(f"ROTATION_{name}", value)
    get_settings.cache_clear()
    previous = signal.getsignal(signal.SIGTERM)
    try:
        with pytest.raises(SystemExit):
            server.run()
    finally:
        signal.signal(signal.SIGTERM, previous)
        get_settings.cache_clear()
    assert calls == [
        {
            "app": "service.main:create_app",
            "factory": True,
            "host": "127.0.0.1",
            "port": 9123,
            "workers": 2,
            "log_level": "info",
            "timeout_keep_alive": 61,
            "limit_connection_max_age": 120,
            "timeout_graceful_shutdown": 21,
            "limit_concurrency": 50,
            "proxy_headers": True,
            "forwarded_allow_ips": "*",
            "access_log": False,  # our JSON access log replaces uvicorn's
            "http": "service.shutdown:DrainingProtocol",
        }
    ]
    assert "PROMETHEUS_MULTIPROC_DIR" not in os.environ  # removed again, with its directory
