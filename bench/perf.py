"""Speed, in one run: the NumPy core against scipy, and the HTTP service against its floors.

Every figure is the median of repeated runs, and every ratio divides two figures measured in the
same run on the same machine. Targets (issue 6) are printed beside the ratios; nothing asserts.

1. Core vs scipy.spatial.transform in the same process, N = 1, 1e3, 1e6: Euler -> matrix,
   quaternion -> Euler, one rotation applied to N points, slerp to N frames, composition of two
   batches of N rotations, quaternion -> MRP and -> Davenport angles, the mean of N rotations,
   aligning N vector pairs, N seeded random rotations.
2. HTTP against a real uvicorn (1 worker) on loopback:
   - single-rotation /v1/convert requests/s at 32 concurrent connections, as a fraction of a
     bare hello-world route on the same server;
   - /v1/rotate with 1e3, 1e5 and 1e6 points as JSON and as binary .npy, against the floor of
     orjson parse + NumPy + orjson dump measured in the same run;
   - /v1/convert of a batch of 1e4 quaternions to matrices, binary .npy in and out against
     JSON.
3. Small requests under wrk, an outside load generator (1 thread, 32 connections; server and
   wrk on different CPUs where there are two), as requests/s relative to the service's own
   GET /healthz on the same server (the same middleware), or, for JSON rotate, to the same work
   written as a default FastAPI handler. Rounds alternate the requests, and each ratio is the
   median of the per-round ratios, so that a slow moment of the machine hits both sides.

Run: ``./dev bench perf`` (``--quick`` for a smoke run with small sizes and short loads).
"""

from __future__ import annotations

import argparse
import io
import json
import os
import re
import shutil
import statistics
import subprocess
import tempfile
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any
from urllib.parse import urlencode

import numpy as np
import orjson
from scipy.spatial.transform import Rotation, Slerp

from service.core import davenport, euler, geometry, interpolation, matrix, mrp, quaternion

from .client import Request, exchange, get, post, run_load, server

Row = tuple[str, str, float, float, str]  # name, size, ours (s), reference (s), target


def median_time(f: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def repeats_for(n: int) -> int:
    return 5 if n >= 1_000_000 else 25 if n >= 1000 else 200


def core_rows(sizes: list[int]) -> list[Row]:
    return [row for n in sizes for row in core_rows_at(n)]


def core_rows_at(n: int) -> list[Row]:
    rng = np.random.default_rng(0)
    rows: list[Row] = []
    reps = repeats_for(n)
    angles = rng.uniform(-np.pi, np.pi, (n, 3))
    q = euler.to_quaternion(angles, "xyz", "extrinsic")
    q_scipy = q[:, [1, 2, 3, 0]]
    size = f"{n:.0e}" if n > 1 else "1"

    def ours_euler() -> object:
        return matrix.from_quaternion(
            euler.to_quaternion(angles, "xyz", "extrinsic"), vectors="column"
        )

    rows.append(("Euler xyz -> matrix", size, median_time(ours_euler, reps),
                 median_time(lambda: Rotation.from_euler("xyz", angles).as_matrix(), reps),
                 "<= 0.25 at 1e6"))  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # scipy's gimbal-lock warning
        scipy_q = Rotation.from_quat(q_scipy)
        rows.append(("quaternion -> Euler zyx", size,
                     median_time(lambda: euler.from_quaternion(q, "zyx", "intrinsic"), reps),
                     median_time(lambda: scipy_q.as_euler("ZYX"), reps), ""))  # fmt: skip
    points = rng.normal(size=(n, 3))
    one, one_scipy = q[0], Rotation.from_quat(q_scipy[0])
    rows.append(("apply 1 rotation to N points", size,
                 median_time(lambda: quaternion.apply(one, points), reps),
                 median_time(lambda: one_scipy.apply(points), reps),
                 "<= 1.5 at 1e6"))  # fmt: skip
    u = np.linspace(0.0, 1.0, n)
    q0, q1 = euler.to_quaternion([[0.1, 0.2, 0.3], [2.0, -1.0, 0.5]], "xyz", "extrinsic")
    spherical = Slerp([0.0, 1.0], Rotation.from_quat(np.stack([q0, q1])[:, [1, 2, 3, 0]]))
    rows.append(("slerp to N frames", size,
                 median_time(lambda: interpolation.slerp(q0, q1, u), reps),
                 median_time(lambda: spherical(u), reps), "<= 0.1 at 1e6"))  # fmt: skip
    p = q[::-1].copy()
    p_scipy = Rotation.from_quat(p[:, [1, 2, 3, 0]])
    rows.append(("compose two batches of N", size,
                 median_time(lambda: quaternion.multiply(p, q), reps),
                 median_time(lambda: p_scipy * scipy_q, reps), ""))  # fmt: skip
    rows.append(("quaternion -> MRP", size, median_time(lambda: mrp.from_quaternion(q), reps),
                 median_time(lambda: scipy_q.as_mrp(), reps), ""))  # fmt: skip
    axes = np.array([[1.0, 2, 0], [-2, 1, 0], [1, 2, 1.5]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # scipy's gimbal-lock warning
        rows.append(("quaternion -> Davenport", size,
                     median_time(lambda: davenport.from_quaternion(q, axes, "intrinsic"), reps),
                     median_time(lambda: scipy_q.as_davenport(axes, "intrinsic"), reps),
                     ""))  # fmt: skip
    rows.append(("mean of N rotations", size, median_time(lambda: geometry.mean(q), reps),
                 median_time(lambda: scipy_q.mean(), reps), ""))  # fmt: skip
    target = points @ matrix.from_quaternion(q[0], vectors="row") + 0.01
    rows.append(("align N vector pairs", size,
                 median_time(lambda: geometry.align(points, target), reps),
                 median_time(lambda: Rotation.align_vectors(target, points), reps),
                 ""))  # fmt: skip
    rows.append(("N random rotations (seeded)", size,
                 median_time(lambda: geometry.random(n, 0), reps),
                 median_time(lambda: Rotation.random(n, rng=np.random.default_rng(0)), reps),
                 ""))  # fmt: skip
    return rows


def npy(a: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, a, allow_pickle=False)
    return buffer.getvalue()


def http_rows(port: int, sizes: list[int], seconds: float) -> list[Row]:
    rows: list[Row] = []
    rotation = {"type": "cardan", "angles": [0.1, 0.2, 0.3]}
    with server(port, app="bench.apps:with_references"):
        run_load(port, [get("warm", "/bench/hello")], connections=32, duration=1.0)
        hello, t_hello = run_load(port, [get("hello", "/bench/hello")], connections=32,
                                  duration=seconds)  # fmt: skip
        rate_hello = hello.total / t_hello
        assert not hello.unexpected, hello.unexpected
        for label, extra in (("all six forms", {}), ("quaternion only", {"to": ["quaternion"]})):
            convert = post("convert", "/v1/convert", orjson.dumps({"rotation": rotation, **extra}))
            conv, t_conv = run_load(port, [convert], connections=32, duration=seconds)
            assert not conv.unexpected, conv.unexpected
            rows.append((f"convert 1 rotation, {label}: s/req", "c=32", t_conv / conv.total,
                         1 / rate_hello, ">= 0.5 of hello (ratio <= 2)"))  # fmt: skip

        rng = np.random.default_rng(1)
        path = "/v1/rotate?" + urlencode({"request": json.dumps({"rotation": rotation})})
        for n in sizes:
            points = rng.normal(size=(n, 3))
            body = orjson.dumps({"rotation": rotation, "points": points},
                                option=orjson.OPT_SERIALIZE_NUMPY)  # fmt: skip
            reps = 3 if n >= 1_000_000 else 7 if n >= 100_000 else 31
            R = matrix.from_quaternion(euler.cardan_to_quaternion(rotation["angles"]),
                                       vectors="row")  # fmt: skip

            def floor(body: bytes = body, R: Any = R) -> object:
                parsed = orjson.loads(body)
                p = np.array(parsed["points"], dtype=np.float64)
                return orjson.dumps({"points": p @ R}, option=orjson.OPT_SERIALIZE_NUMPY)

            as_json = post("json", "/v1/rotate", body)
            as_npy = post("npy", path, npy(points), content_type="application/x-npy",
                          accept="application/x-npy")  # fmt: skip

            def call(request: Request) -> Callable[[], object]:
                def run() -> object:
                    status, reply = exchange(port, request)
                    assert status == 200, reply[:300]
                    return reply

                return run

            size = f"{n:.0e}"
            t_floor = median_time(floor, reps)
            t_json = median_time(call(as_json), reps)
            rows.append(("rotate JSON vs orjson+NumPy floor", size, t_json, t_floor,
                         "<= 2 at 1e5"))  # fmt: skip
            t_binary = median_time(call(as_npy), reps)
            rows.append(("rotate binary .npy vs JSON", size, t_binary, t_json,
                         "<= 0.1 at 1e6"))  # fmt: skip

        # a batch of quaternions to matrices, up to the batch limit: .npy in and out vs JSON
        m = min(max(sizes), 10_000)
        quaternions = rng.normal(size=(m, 4))
        rotations = [dict(zip("wxyz", row, strict=True)) | {"type": "quaternion"}
                     for row in quaternions.tolist()]  # fmt: skip
        as_json = post("json", "/v1/convert", orjson.dumps({"rotations": rotations,
                                                            "to": ["matrix"]}))  # fmt: skip
        path = "/v1/convert?" + urlencode({"request": json.dumps({"to": ["matrix"]})})
        as_npy = post("npy", path, npy(quaternions), content_type="application/x-npy",
                      accept="application/x-npy")  # fmt: skip
        t_json = median_time(call(as_json), 15)
        rows.append(("convert N quaternions -> matrices: .npy vs JSON", f"{m:.0e}",
                     median_time(call(as_npy), 15), t_json, ""))  # fmt: skip
    return rows


# --- wrk -------------------------------------------------------------------------------------

WRK_SCRIPT = """
wrk.method = os.getenv("METHOD")
local path = os.getenv("BODY")
if path ~= "" then
  local f = io.open(path, "rb"); wrk.body = f:read("*all"); f:close()
  wrk.headers["Content-Type"] = os.getenv("CTYPE")
end
local accept = os.getenv("ACCEPT")
if accept ~= "" then wrk.headers["Accept"] = accept end
"""


@dataclass(frozen=True)
class Load:
    """One kind of request for wrk: what to send, and the ratio it is measured against."""

    name: str
    path: str
    body: bytes = b""
    content_type: str = "application/json"
    accept: str = ""
    against: str = "GET /healthz"
    target: str = ""


def wrk_loads(points: np.ndarray) -> list[Load]:
    rotation = {"type": "cardan", "angles": [0.1, 0.2, 0.3]}
    query = urlencode({"request": json.dumps({"rotation": rotation})})
    as_json = orjson.dumps(
        {"rotation": rotation, "points": points}, option=orjson.OPT_SERIALIZE_NUMPY
    )
    reference = orjson.dumps({"angles": rotation["angles"], "points": points},
                             option=orjson.OPT_SERIALIZE_NUMPY)  # fmt: skip
    return [
        Load("GET /healthz", "/healthz", against=""),
        Load("control: bare POST route, same body", "/bench/post",
             orjson.dumps({"rotation": rotation, "to": ["quaternion"]})),
        Load("convert 1 Cardan rotation, all six forms", "/v1/convert",
             orjson.dumps({"rotation": rotation}), target=">= 0.60"),
        Load("convert 1 rotation, quaternion only", "/v1/convert",
             orjson.dumps({"rotation": rotation, "to": ["quaternion"]}), target=">= 0.90"),
        Load("control: bare POST route echoing the .npy", f"/bench/echo?{query}", npy(points),
             "application/x-npy", "application/x-npy"),
        Load(f"rotate {len(points):,} points, .npy in and out", f"/v1/rotate?{query}",
             npy(points), "application/x-npy", "application/x-npy", target=">= 0.70"),
        Load("default FastAPI rotate (reference)", "/bench/reference/rotate", reference,
             against=""),
        Load(f"rotate {len(points):,} points, JSON", "/v1/rotate", as_json,
             against="default FastAPI rotate (reference)", target=">= 5x"),
    ]  # fmt: skip


def run_wrk(port: int, load: Load, seconds: float, folder: str, cpus: set[int] | None) -> float:
    """Requests/s of one wrk run; every answer must be a 2xx (else the figure is worthless)."""
    body = ""
    if load.body:
        body = os.path.join(folder, re.sub(r"\W+", "_", load.name))
        with open(body, "wb") as f:
            f.write(load.body)
    env = {**os.environ, "METHOD": "POST" if load.body else "GET", "BODY": body,
           "CTYPE": load.content_type, "ACCEPT": load.accept}  # fmt: skip
    script = os.path.join(folder, "load.lua")
    command = ["wrk", "-t1", "-c32", f"-d{seconds:g}s", "-s", script,
               f"http://127.0.0.1:{port}{load.path}"]  # fmt: skip

    def pin() -> None:
        if cpus:
            os.sched_setaffinity(0, cpus)

    run = subprocess.run(command, env=env, capture_output=True, text=True, check=True,
                         preexec_fn=pin)  # fmt: skip
    if "Non-2xx" in run.stdout or "Socket errors" in run.stdout:
        raise RuntimeError(f"{load.name}: wrk saw failed requests:\n{run.stdout}")
    found = re.search(r"Requests/sec:\s+([0-9.]+)", run.stdout)
    if not found:
        raise RuntimeError(f"no figure from wrk:\n{run.stdout}")
    return float(found[1])


def no_op_loads(points: np.ndarray) -> list[Load]:
    """For ``--no-ops``: each operation beside a route that parses its request as it does and
    answers without working (bench.apps.with_no_ops), and the controls."""
    loads = {load.name: load for load in wrk_loads(points)}
    convert, rotate = (loads["convert 1 rotation, quaternion only"],
                       loads[f"rotate {len(points):,} points, .npy in and out"])  # fmt: skip
    return [
        loads["GET /healthz"],
        loads["control: bare POST route, same body"],
        Load("no-op convert (parses, answers a constant)", "/bench/no-op/convert", convert.body),
        convert,
        loads["control: bare POST route echoing the .npy"],
        Load("no-op rotate (parses, answers the points)",
             "/bench/no-op/rotate" + rotate.path[rotate.path.index("?"):], rotate.body,
             rotate.content_type, rotate.accept),
        rotate,
    ]  # fmt: skip


def wrk_table(
    port: int, seconds: float, rounds: int, no_ops: bool = False
) -> list[tuple[Load, float, float]]:
    """(load, median requests/s, median ratio to its reference) for every load."""
    points = np.random.default_rng(2).normal(size=(1000, 3))
    loads = no_op_loads(points) if no_ops else wrk_loads(points)
    app = "bench.apps:with_no_ops" if no_ops else "bench.apps:with_references"
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    server_cpus, wrk_cpus = ({cpus[0]}, set(cpus[1:])) if len(cpus) > 1 else (None, None)
    rates: dict[str, list[float]] = {load.name: [] for load in loads}
    with (
        tempfile.TemporaryDirectory() as folder,
        server(port, app=app) as proc,
    ):
        with open(os.path.join(folder, "load.lua"), "w") as f:
            f.write(WRK_SCRIPT)
        if server_cpus:
            os.sched_setaffinity(proc.pid, server_cpus)
        for load in loads:  # warm up, and check that each answers 200
            run_wrk(port, load, 1, folder, wrk_cpus)
        for _ in range(rounds):
            for load in loads:
                rates[load.name].append(run_wrk(port, load, seconds, folder, wrk_cpus))
    table = []
    for load in loads:
        ratio = float("nan")
        if load.against:
            ratio = statistics.median(
                ours / ref for ours, ref in zip(rates[load.name], rates[load.against], strict=True)
            )
        table.append((load, statistics.median(rates[load.name]), ratio))
    return table


def print_wrk_table(table: list[tuple[Load, float, float]], rounds: int, seconds: float) -> None:
    print(f"\nSmall requests under wrk (1 thread, 32 connections, 1 worker; median of {rounds} "
          f"alternating rounds of {seconds:g} s)")  # fmt: skip
    print(f"{'request':<45} {'req/s':>8}  {'ratio':>6}  {'of':<36} target")
    print("(the controls are routes first in the route list that read the body and do no work:"
          " what a\n POST, or a POST with a 24 KB body and answer, costs on this stack apart from"
          " route matching)")  # fmt: skip
    for load, rate, ratio in table:
        shown = f"{ratio:6.2f}" if ratio == ratio else "      "
        print(f"{load.name:<45} {rate:>8,.0f}  {shown}  {load.against:<36} {load.target}")


def print_table(title: str, rows: list[Row], unit: str = "ms") -> None:
    print(f"\n{title}")
    print(f"{'measurement':<40} {'N':>6} {'ours':>12} {'reference':>12} {'ratio':>7}  target")
    for name, size, ours, ref, target in rows:
        print(f"{name:<40} {size:>6} {ours * 1e3:>9.3f} {unit} {ref * 1e3:>9.3f} {unit} "
              f"{ours / ref:>7.3f}  {target}")  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="small sizes, short loads (smoke)")
    parser.add_argument("--port", type=int, default=18941)
    parser.add_argument("--skip-http", action="store_true")
    parser.add_argument("--rounds", type=int, default=5, help="wrk rounds (default 5)")
    parser.add_argument("--wrk-only", action="store_true", help="only the wrk table")
    parser.add_argument("--no-ops", action="store_true",
                        help="only a wrk table of the operations beside routes that parse their "
                        "requests and do no work: what their work costs, and what the rest "
                        "does")  # fmt: skip
    args = parser.parse_args(argv)
    if args.wrk_only or args.no_ops:
        rounds, seconds = (1, 1.0) if args.quick else (args.rounds, 3.0)
        table = wrk_table(args.port + 1, seconds, rounds, no_ops=args.no_ops)
        print_wrk_table(table, rounds, seconds)
        return
    core_sizes = [1, 1000] if args.quick else [1, 1000, 1_000_000]
    http_sizes = [1000, 10_000] if args.quick else [1000, 100_000, 1_000_000]
    print_table("Core vs scipy (median seconds per call; ratio = ours / scipy)",
                core_rows(core_sizes))  # fmt: skip
    if not args.skip_http:
        rows = http_rows(args.port, http_sizes, 1.0 if args.quick else 5.0)
        print_table("HTTP, 1 uvicorn worker on loopback (ratio = ours / reference)", rows)
        for name, _, ours, ref, _ in rows[:2]:
            print(f"  {name.split(':')[0]}: {1 / ours:,.0f} req/s vs hello-world "
                  f"{1 / ref:,.0f} req/s = {ref / ours:.0%} of hello-world")  # fmt: skip
        if shutil.which("wrk"):
            rounds, seconds = (1, 1.0) if args.quick else (args.rounds, 3.0)
            print_wrk_table(wrk_table(args.port + 1, seconds, rounds), rounds, seconds)
        else:
            print("\nwrk not found (Debian package wrk): the outside-load table is left out")


if __name__ == "__main__":
    main()
