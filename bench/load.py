"""Bounded load and soak test: a mix of good and bad requests against a real server on loopback.

Defaults (the issue's target): 64 keep-alive connections for at least 60 s and at least 100,000
requests (hard stop at 300 s), mixing convert, rotate, slerp and bad requests. Reports
requests/s, p50/p99 latency, unexpected answers and the server's resident memory after warm-up
and at the end. Run: ``./dev bench load`` (or ``python -m bench.load --help``).
"""

from __future__ import annotations

import argparse
import json

from .client import Request, get, percentile, post, rss_bytes, run_load, server

ROT = {"type": "cardan", "angles": [0.1, 0.2, 0.3]}


def mix() -> list[Request]:
    def body(obj: object) -> bytes:
        return json.dumps(obj).encode()

    points = [[i * 0.1, 1.0, -i * 0.2] for i in range(100)]
    good = [
        post("convert", "/v1/convert", body({"rotation": ROT})),
        post("convert-batch", "/v1/convert",
             body({"rotations": [ROT] * 20, "to": ["quaternion", "matrix"]})),
        post("rotate-100", "/v1/rotate", body({"rotation": ROT, "points": points})),
        post("slerp-10", "/v1/slerp", body({"start": ROT, "frames": 10, "to": ["quaternion"],
                                            "end": {"type": "cardan", "angles": [1, -1, 2]}})),
        post("compose", "/v1/compose", body({"rotations": [ROT] * 5})),
        get("healthz", "/healthz"),
    ]  # fmt: skip
    bad = [
        post("bad-json", "/v1/convert", b'{"rotation": ', 400),
        post("bad-zero-quaternion", "/v1/convert",
             body({"rotation": {"type": "quaternion", "w": 0, "x": 0, "y": 0, "z": 0}}), 422),
        post("bad-nan", "/v1/rotate",
             b'{"rotation": {"type": "cardan", "angles": [0, 0, 0]}, "points": [[NaN, 0, 0]]}',
             422),
        post("bad-content-type", "/v1/convert", body({"rotation": ROT}), 415, "text/plain"),
        get("bad-route", "/v1/nowhere", 404),
    ]  # fmt: skip
    # four good requests for every bad one
    return [*good, *good, *good, *good[:2], *bad]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--port", type=int, default=18931)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--connections", type=int, default=64)
    parser.add_argument("--duration", type=float, default=60.0, help="minimum seconds")
    parser.add_argument("--requests", type=int, default=100_000, help="minimum requests")
    parser.add_argument("--max-duration", type=float, default=300.0, help="hard stop, seconds")
    parser.add_argument("--check", action="store_true",
                        help="exit 1 on any unexpected answer, connection error or server death "
                        "(for a CI smoke run; never on timings)")  # fmt: skip
    args = parser.parse_args(argv)

    requests = mix()
    with server(args.port, workers=args.workers) as proc:
        warm, _ = run_load(args.port, requests, connections=args.connections,
                           duration=2.0, min_requests=2_000)  # fmt: skip
        before = rss_bytes(proc.pid)
        tally, elapsed = run_load(
            args.port, requests, connections=args.connections, duration=args.duration,
            min_requests=args.requests, max_duration=args.max_duration,
        )  # fmt: skip
        after = rss_bytes(proc.pid)
        alive = proc.poll() is None

    growth = (after - before) / before * 100
    print(f"connections {args.connections}, workers {args.workers}, "
          f"warm-up {warm.total} requests")  # fmt: skip
    print(f"requests     {tally.total} in {elapsed:.1f} s = {tally.total / elapsed:,.0f} req/s")
    print(f"latency      p50 {percentile(tally.latencies, 0.5) * 1e3:.2f} ms, "
          f"p99 {percentile(tally.latencies, 0.99) * 1e3:.2f} ms, "
          f"max {max(tally.latencies) * 1e3:.2f} ms")  # fmt: skip
    print("mix          " + ", ".join(f"{k} {v}" for k, v in sorted(tally.counts.items())))
    print(f"unexpected   {sum(tally.unexpected.values())} {tally.unexpected or ''}".rstrip())
    print(f"transport    {tally.transport_errors} connection errors")
    print(f"memory       RSS {before / 2**20:.1f} MiB after warm-up -> {after / 2**20:.1f} MiB "
          f"at the end ({growth:+.1f} %)")  # fmt: skip
    print(f"server       {'still serving' if alive else 'DIED'}")
    if args.check and (tally.unexpected or tally.transport_errors or not alive):
        raise SystemExit(1)


if __name__ == "__main__":
    main()
