"""Service settings, read from environment variables prefixed ``ROTATION_`` (e.g. ROTATION_PORT)."""

from __future__ import annotations

from functools import lru_cache
from typing import Annotated, Literal

from pydantic import Field, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

LogLevel = Literal["critical", "error", "warning", "info", "debug", "trace"]


class Settings(BaseSettings):
    """Every limit that bounds a request's work, and how the server runs."""

    model_config = SettingsConfigDict(env_prefix="ROTATION_", extra="forbid", frozen=True)

    host: str = Field("127.0.0.1", description="Interface to listen on.")
    port: int = Field(8000, ge=1, le=65535, description="TCP port.")
    workers: int = Field(1, ge=1, le=64, description="uvicorn worker processes.")
    log_level: LogLevel = Field("info", description="uvicorn log level.")

    max_rotations: int = Field(
        10_000, ge=1, description="Rotations per request (convert batch, compose)."
    )
    max_points: int = Field(1_000_000, ge=1, description="Points per request (rotate).")
    max_frames: int = Field(
        10_000, ge=2, description="Output frames per request (slerp, keyframes, trajectories)."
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
    docs_enabled: bool = Field(True, description="Serve /docs and /openapi.json.")

    max_body_bytes: int = Field(
        128 * 1024 * 1024,
        ge=1024,
        description="Largest request body in bytes (413 beyond, checked before parsing).",
    )
    body_timeout: float = Field(
        30.0, gt=0, description="Seconds a client may take to send its whole request body (408)."
    )
    max_concurrency: int = Field(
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
