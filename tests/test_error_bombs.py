"""Bodies made of validation errors, against a real single-worker server: each must answer a
4xx within a second and raise the worker's peak memory by less than 100 MB.

A body of a few MB can hold a million invalid values; listing 20 of them once cost 4.8 s of CPU
and 1.3 GB (every error was materialised), enough to get the worker killed. Lists now stop at
their first bad item, and the errors of unknown keys are read without building them all.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import httpx
import pytest

from .servers import serve

ROT = b'{"type": "cardan", "angles": [0, 0, 0]}'
REPEAT = 1_200_000

BOMBS = {
    # `to` with 1.2 M invalid forms (2.4 MB)
    "output-forms": (
        "/v1/convert", b'{"rotation": ' + ROT + b', "to": [' + b"0," * REPEAT + b"0]}"
    ),
    # slerp `times` of booleans
    "slerp-times": (
        "/v1/slerp",
        b'{"start": ' + ROT + b', "end": ' + ROT + b', "times": [' + b"true," * REPEAT + b"true]}",
    ),
    # 300,000 points that are not numbers (2.4 MB)
    "bad-points": (
        "/v1/rotate",
        b'{"rotation": ' + ROT + b', "points": [' + b'["a",0,0],' * 300_000 + b"[0,0,0]]}",
    ),
    # compose batches of 1.2 M numbers that are not rotations, in nested lists
    "batch-lists": ("/v1/compose", b'{"batches": [[' + b"1," * REPEAT + b"1]]}"),
    # 200,000 unknown keys: every one is an error of its own
    "unknown-keys": (
        "/v1/convert",
        b'{"rotation": ' + ROT + b", "
        + b", ".join(b'"k%d": 0' % i for i in range(200_000)) + b"}",
    ),
}  # fmt: skip


def peak_rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    raise AssertionError("no VmHWM")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("name", BOMBS)
def test_a_body_of_errors_is_answered_quickly_and_cheaply(name: str) -> None:
    path, body = BOMBS[name]
    with serve(workers="1") as server, httpx.Client(base_url=server.base, timeout=30) as client:
        # warm up the operation, so that the peak below is the bomb's alone
        client.post(
            path, content=BOMBS[name][1][:0] or b"{}", headers={"content-type": "application/json"}
        )
        before = peak_rss_mb(server.process.pid)
        start = time.monotonic()
        r = client.post(path, content=body, headers={"content-type": "application/json"})
        elapsed = time.monotonic() - start
        growth = peak_rss_mb(server.process.pid) - before
        assert r.status_code in (413, 422), r.text[:300]
        assert r.headers["content-type"] == "application/problem+json"
        assert len(r.content) < 20_000
        assert elapsed < 1.0, f"{name}: {elapsed:.2f} s"
        assert growth < 100, f"{name}: peak RSS grew {growth:.0f} MB"
        assert client.get("/healthz").status_code == 200
