"""Service settings, read from environment variables prefixed ``ROTATION_`` (e.g. ROTATION_PORT)."""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

LogLevel = Literal["critical", "error", "warning", "info", "debug", "trace"]
MAX_WORKERS = 64


def available_cpus(cgroup: Path = Path("/sys/fs/cgroup")) -> int:
    """CPUs this process may use: its CPU affinity (``taskset``, a cpuset), capped by the cgroup CPU
    quota that ``docker run --cpus`` or a Kubernetes CPU limit sets, rounded down, at least 1.

    ``os.cpu_count()`` alone counts the host's CPUs, so a container limited to 1 CPU on a 32-core
    node would start 32 workers that the quota then throttles.
    """
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cpus = os.cpu_count() or 1
    quota = _cgroup_cpu_quota(cgroup)
    if quota is not None:
        cpus = min(cpus, int(quota))
    return max(1, cpus)


def _cgroup_cpu_quota(root: Path) -> float | None:
    """The CPU quota in CPUs, from cgroup v2 ``cpu.max`` or v1 ``cpu.cfs_quota_us`` / ``period``
    as a container sees its own cgroup; None when unlimited or unreadable."""
    try:
        quota, period = (root / "cpu.max").read_text().split()
        return None if quota == "max" else int(quota) / int(period)
    except (OSError, ValueError):
        pass
    try:
        quota_us = int((root / "cpu" / "cpu.cfs_quota_us").read_text())
        period_us = int((root / "cpu" / "cpu.cfs_period_us").read_text())
    except (OSError, ValueError):
        return None
    return quota_us / period_us if quota_us > 0 and period_us > 0 else None


def _default_workers() -> int:
    return min(available_cpus(), MAX_WORKERS)


class Settings(BaseSettings):
    """Every limit that bounds a request's work, and how the server runs."""

    model_config = SettingsConfigDict(env_prefix="ROTATION_", extra="forbid", frozen=True)

    host: str = Field("127.0.0.1", description="Interface to listen on.")
    port: int = Field(8000, ge=1, le=65535, description="TCP port.")
    workers: int = Field(
        default_factory=_default_workers,
        ge=1,
        le=MAX_WORKERS,
        description="uvicorn worker processes (default: the CPUs the process may use).",
    )
    log_level: LogLevel = Field("info", description="uvicorn log level.")
    keep_alive_timeout: int = Field(
        5, ge=1, description="Seconds an idle keep-alive connection is kept open."
    )
    connection_max_age: int | None = Field(
        None,
        ge=1,
        description="Close a connection after its next response once it is this many seconds old "
        "(minus up to 10 % jitter), so long-lived clients spread over workers and replicas again.",
    )
    graceful_timeout: int = Field(
        8,
        ge=1,
        description="Seconds that in-flight requests get to finish after SIGTERM before they are "
        "cancelled (below Docker's 10 s stop timeout).",
    )
    limit_concurrency: int | None = Field(
        None,
        ge=1,
        description="uvicorn's cap on connections + tasks per worker, beyond which it answers a "
        "plain 503 (default: none).",
    )
    proxy_headers: bool = Field(
        True,
        description="Trust X-Forwarded-For / X-Forwarded-Proto from forwarded_allow_ips.",
    )
    forwarded_allow_ips: str = Field(
        "127.0.0.1,::1",
        description="Comma-separated IPs or networks whose proxy headers are trusted, or *.",
    )

    max_rotations: int = Field(
        10_000, ge=1, description="Rotations per request (convert batch, compose)."
    )
    max_points: int = Field(
        1_000_000,
        ge=1,
        description="Points per request (rotate, transform apply, slerp, trajectory).",
    )
    max_frames: int = Field(
        10_000,
        ge=2,
        description="Output frames per request (slerp, keyframes, trajectory, motion; after the "
        "first frame for integrate and rigid body).",
    )
    max_frame_points: int = Field(
        1_000_000, ge=1, description="Frames x points per request (points carried per frame)."
    )
    max_keys: int = Field(10_000, ge=2, description="Keyframes per timeline request.")
    max_steps: int = Field(
        100_000, ge=1, description="Integration steps per request (integrate, rigid body)."
    )
    matrix_tolerance: float = Field(
        1e-6,
        gt=0,
        le=0.1,
        description="Largest max |RᵀR − I| accepted for an input rotation matrix.",
    )
    docs_enabled: bool = Field(True, description="Serve /docs, /redoc and /openapi.json.")
    playground_enabled: bool = Field(
        True, description="Serve the interactive page /playground (and redirect / there)."
    )

    max_body_bytes: int = Field(
        128 * 1024 * 1024,
        ge=1024,
        description="Largest request body in bytes (413 beyond, checked before parsing).",
    )
    body_timeout: float = Field(
        30.0, gt=0, description="Seconds a client may take to send its whole request body (408)."
    )
    send_timeout: float = Field(
        20.0,
        gt=0,
        description="Seconds a client may take to accept each 256 KiB of an answer; past it the "
        "rest is dropped and the connection closed, so a client that does not read cannot hold "
        "a large answer (up to ~70 MB) in memory.",
    )
    inline_max_bytes: int = Field(
        256 * 1024,
        ge=0,
        description="Bodies up to this size are computed on the event loop; larger ones (and "
        "the long-running operations) in the thread pool, so they cannot stall other requests.",
    )
    max_in_flight: int = Field(
        256, ge=1, description="Requests in flight per worker before answering 503 + Retry-After."
    )
    api_keys: Annotated[tuple[str, ...], NoDecode] = Field(
        (),
        description="Accepted API keys, comma-separated; empty (default) = no key needed. "
        "Clients send one in X-API-Key (or Authorization: Bearer). /healthz is exempt.",
    )
    cors_origins: Annotated[tuple[str, ...], NoDecode] = Field(
        (), description="Origins allowed by CORS, comma-separated; empty (default) = CORS off."
    )
    access_log: bool = Field(True, description="One JSON line per request on stdout.")
    metrics_enabled: bool = Field(True, description="Serve Prometheus metrics at /metrics.")

    @property
    def max_json_tokens(self) -> int:
        """Commas, brackets and braces a JSON body may hold: enough for the largest request the
        count limits allow (a point is 3 numbers in 1 array: 4 tokens; a rotation, transform,
        key or frame at most 30), counted before parsing. Parsing builds Python objects, about
        500 bytes per point, and the count limits are only known after it; without this bound
        a 128 MiB body of 8-byte points would need ~6 GB before its 413."""
        return (
            4 * self.max_points + 30 * (self.max_rotations + self.max_keys + self.max_frames) + 1000
        )

    @property
    def max_json_members(self) -> int:
        """Colons (object members) a JSON body may hold: a rotation, key, transform or step
        has at most 12, counted with the rotation inside it. Every unknown key is a validation
        error of its own, so without this bound a few MB of ``"a1": 0, "a2": 0, ...`` would
        make 10⁵-10⁶ errors (seconds of CPU and hundreds of MB to report)."""
        return 12 * (self.max_rotations + self.max_keys) + 1000

    @field_validator("api_keys", "cors_origins", mode="before")
    @classmethod
    def _split_commas(cls, value: object) -> object:
        if isinstance(value, str):
            return tuple(part.strip() for part in value.split(",") if part.strip())
        return value

    @field_validator("api_keys")
    @classmethod
    def _long_enough(cls, keys: tuple[str, ...]) -> tuple[str, ...]:
        short = [k for k in keys if len(k) < 16]
        if short:
            raise ValueError("API keys must be at least 16 characters long")
        return keys


@lru_cache
def get_settings() -> Settings:
    """Settings from the environment, read once per process."""
    return Settings()
