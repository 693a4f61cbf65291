"""Shared fixtures. Hypothesis runs derandomised (the "ci" profile) unless HYPOTHESIS_PROFILE says
otherwise, so every run checks the same examples."""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, settings

from service.config import Settings
from service.main import create_app

settings.register_profile(
    "ci",
    derandomize=True,
    max_examples=200,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", max_examples=1000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(scope="session")
def client() -> Iterator[TestClient]:
    with TestClient(create_app(Settings())) as c:
        yield c


@pytest.fixture(scope="session")
def small_client() -> Iterator[TestClient]:
    """An app with tiny limits, to exercise the limit checks cheaply."""
    with TestClient(create_app(Settings(max_rotations=3, max_points=5))) as c:
        yield c
