"""The Python client's JSON and .npy transports side by side, to place its binary threshold.

For each size, the median wall time of one ``Client`` call (encoding, HTTP on loopback, the
server's work, decoding into NumPy) with the transport forced to JSON (``binary_threshold=None``)
and to .npy (``binary_threshold=0``), against one uvicorn worker, interleaved in one run:

- ``rotate``: N points in, N points out;
- ``slerp``: N answer rows as 16 frames of N / 16 points, and as N frames of 1 point; a binary
  answer costs a second request (the frames' rotations as JSON beside the points' array).

The client's ``BINARY_THRESHOLD`` is about where .npy starts to win for ``rotate``; slerp's
answer goes binary from ``SLERP_SPLIT`` times as many rows.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from functools import partial

import numpy as np
from rotation_client import BINARY_THRESHOLD, Client, cardan
from rotation_client.client import SLERP_SPLIT

from tests.servers import free_port

from .client import server


def _median(call: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def measure(base: str, sizes: list[int], repeats: int) -> list[tuple[str, int, float, float]]:
    rows = []
    rotation = cardan(0.1, 0.2, 0.3)
    with Client(base, binary_threshold=None) as text, Client(base, binary_threshold=0) as npy:
        for n in sizes:
            points = np.random.default_rng(n).normal(size=(n, 3))
            r = max(5, repeats if n <= 4096 else repeats // 10)

            def rotate(client: Client, points: np.ndarray = points) -> object:
                return client.rotate(rotation=rotation, points=points)

            def slerp(client: Client, frames: int, carried: np.ndarray) -> object:
                return client.slerp(start=rotation, end=cardan(1, 2, 3), frames=frames,
                                    points=carried, to="quaternion")  # fmt: skip

            def wide(client: Client, n: int = n, points: np.ndarray = points) -> object:
                return slerp(client, 16, points[: n // 16])

            def long(client: Client, n: int = n, points: np.ndarray = points) -> object:
                return slerp(client, max(n, 2), points[:1])

            calls: list[tuple[str, Callable[[Client], object]]] = [("rotate", rotate)]
            if n >= 16:
                calls.append(("slerp 16 frames", wide))
            if n <= 10_000:
                calls.append(("slerp 1 point", long))
            for name, call in calls:
                # interleaved, so that drifts of the shared machine hit both alike
                json_t, npy_t = [], []
                for _ in range(3):
                    json_t.append(_median(partial(call, text), r))
                    npy_t.append(_median(partial(call, npy), r))
                rows.append((name, n, statistics.median(json_t), statistics.median(npy_t)))
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="few sizes and repeats (smoke)")
    parser.add_argument("--repeats", type=int, default=40)
    args = parser.parse_args(argv)
    sizes = [1, 64, 1000] if args.quick else [1, 8, 16, 32, 48, 64, 96, 128, 256, 1024, 4096,
                                              10_000, 100_000]  # fmt: skip
    port = free_port()
    with server(port):
        rows = measure(f"http://127.0.0.1:{port}", sizes, 5 if args.quick else args.repeats)
    print("Client call, median ms (JSON vs .npy, same server, interleaved)")
    print(f"{'operation':<16} {'N rows':>7} {'JSON':>10} {'.npy':>10} {'npy/JSON':>9}")
    for name, n, json_t, npy_t in rows:
        print(f"{name:<16} {n:>7} {json_t * 1e3:>10.3f} {npy_t * 1e3:>10.3f} "
              f"{npy_t / json_t:>9.2f}")  # fmt: skip
    print(f"BINARY_THRESHOLD = {BINARY_THRESHOLD}, SLERP_SPLIT = {SLERP_SPLIT}")
