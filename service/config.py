"""Service settings, read from environment variables prefixed ``ROTATION_`` (e.g. ROTATION_PORT)."""

from __future__ import annotations

from functools import lru_cache
from typing import Literal

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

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


@lru_cache
def get_settings() -> Settings:
    """Settings from the environment, read once per process."""
    return Settings()
