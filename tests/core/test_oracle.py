"""scipy as an independent oracle for every conversion path (see tests/oracle.py)."""

from __future__ import annotations

from ..oracle import measure

TOLERANCE = 1e-12


def test_every_path_matches_scipy() -> None:
    errors = measure()
    assert len(errors) >= 20
    worst = {path: e for path, e in errors.items() if not e <= TOLERANCE}
    assert not worst, f"paths off by more than {TOLERANCE}: {worst}"
