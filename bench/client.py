"""A minimal HTTP/1.1 keep-alive load generator on asyncio streams (loopback benchmarks only).

Requests are encoded once; each connection sends one request at a time and reads the reply by
Content-Length. It does far less work per request than a general client (httpx spends more CPU
per request than the server does on small ones), so on a 2-core machine the server, not the
client, is what gets measured.
"""

from __future__ import annotations

import asyncio
import os
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import httpx

from tests.servers import stop_group


@dataclass(frozen=True)
class Request:
    """A request template: name, raw bytes, and the status it must get."""

    name: str
    raw: bytes
    expect: int


def post(name: str, path: str, body: bytes, expect: int = 200,
         content_type: str = "application/json", accept: str | None = None) -> Request:  # fmt: skip
    head = (
        f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: {content_type}\r\n"
        f"Content-Length: {len(body)}\r\n"
    )
    if accept:
        head += f"Accept: {accept}\r\n"
    return Request(name, head.encode() + b"\r\n" + body, expect)


def exchange(port: int, request: Request) -> tuple[int, bytes]:
    """One request on a fresh connection, read with large buffers (for multi-MB payloads,
    where a general client's per-chunk overhead would be measured instead of the server)."""
    with socket.create_connection(("127.0.0.1", port)) as s:
        s.sendall(request.raw)
        reply = s.makefile("rb", buffering=1 << 20)
        status = int(reply.readline().split()[1])
        length = 0
        while (line := reply.readline()) not in (b"\r\n", b""):
            if line[:15].lower() == b"content-length:":
                length = int(line[15:])
        return status, reply.read(length)


def get(name: str, path: str, expect: int = 200) -> Request:
    return Request(name, f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".encode(), expect)


@dataclass
class Tally:
    latencies: list[float] = field(default_factory=list)
    counts: dict[str, int] = field(default_factory=dict)
    unexpected: dict[str, int] = field(default_factory=dict)
    transport_errors: int = 0

    @property
    def total(self) -> int:
        return len(self.latencies)


async def _connection(
    port: int, pick: Callable[[int], Request], tally: Tally, stop: Callable[[], bool], seed: int
) -> None:
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    n = seed
    try:
        while not stop():
            request = pick(n)
            n += 1
            start = time.perf_counter()
            writer.write(request.raw)
            status_line = await reader.readline()
            length = 0
            while (line := await reader.readline()) not in (b"\r\n", b""):
                if line[:15].lower() == b"content-length:":
                    length = int(line[15:])
            await reader.readexactly(length)
            tally.latencies.append(time.perf_counter() - start)
            status = int(status_line.split()[1])
            tally.counts[request.name] = tally.counts.get(request.name, 0) + 1
            if status != request.expect:
                key = f"{request.name}: {status}"
                tally.unexpected[key] = tally.unexpected.get(key, 0) + 1
    except (ConnectionError, asyncio.IncompleteReadError, IndexError, ValueError):
        tally.transport_errors += 1
    finally:
        writer.close()


def run_load(
    port: int,
    requests: Sequence[Request],
    *,
    connections: int,
    duration: float,
    min_requests: int = 0,
    max_duration: float | None = None,
) -> tuple[Tally, float]:
    """Cycle through ``requests`` on ``connections`` keep-alive connections until ``duration``
    seconds have passed and ``min_requests`` are done (but never past ``max_duration``).
    Returns the tally and the elapsed time."""
    tally = Tally()
    start = time.perf_counter()
    limit = max_duration if max_duration is not None else max(duration * 5, duration + 60)

    def stop() -> bool:
        elapsed = time.perf_counter() - start
        return elapsed >= limit or (elapsed >= duration and tally.total >= min_requests)

    def pick(n: int) -> Request:
        return requests[n % len(requests)]

    async def main() -> None:
        await asyncio.gather(
            *(_connection(port, pick, tally, stop, seed=i * 7) for i in range(connections))
        )

    asyncio.run(main())
    return tally, time.perf_counter() - start


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))] if ordered else float("nan")


def rss_bytes(pid: int) -> int:
    """Resident memory of a process and its children (uvicorn workers), from /proc."""
    total = 0
    pids = [pid]
    children = Path(f"/proc/{pid}/task/{pid}/children")
    if children.exists():
        pids += [int(p) for p in children.read_text().split()]
    for p in pids:
        for line in Path(f"/proc/{p}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                total += int(line.split()[1]) * 1024
    return total


@contextmanager
def server(
    port: int,
    app: str = "service.main:create_app",
    workers: int = 1,
    extra_env: dict[str, str] | None = None,
) -> Iterator[subprocess.Popen[bytes]]:
    """uvicorn serving ``app`` (a factory) on 127.0.0.1:port, one BLAS thread per worker."""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
           "ROTATION_ACCESS_LOG": "false", **(extra_env or {})}  # fmt: skip
    cmd = [sys.executable, "-m", "uvicorn", app, "--factory", "--host", "127.0.0.1",
           "--port", str(port), "--workers", str(workers), "--log-level", "warning",
           "--no-access-log"]  # fmt: skip
    proc = subprocess.Popen(cmd, env=env, cwd=Path(__file__).resolve().parents[1],
                            start_new_session=True)  # fmt: skip
    try:
        deadline = time.monotonic() + 30
        while True:
            try:
                if httpx.get(f"http://127.0.0.1:{port}/healthz", timeout=1).status_code == 200:
                    break
            except httpx.TransportError:
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise RuntimeError("benchmark server did not start") from None
                time.sleep(0.1)
        yield proc
    finally:
        stop_group(proc)
