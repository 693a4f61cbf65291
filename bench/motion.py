"""Figure 1's error, the rigid body's conservation errors, and how long 10,000 steps take in the
core, in-process through the ASGI app, and over real HTTP against a uvicorn server."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import httpx
import numpy as np
from fastapi.testclient import TestClient

from service.config import Settings
from service.core import quaternion, rigid_body
from service.core.motion import trajectory
from service.main import create_app
from tests.servers import free_port

from .client import server

PI = np.pi
OMEGA = np.array([0.3, -0.5, 1.0])
DT = 0.01 * 2 * PI / float(np.linalg.norm(OMEGA))  # 1 % of the rotation period
BODIES: dict[str, tuple[Any, list[float]]] = {
    "I = (1, 2, 3)": ([1.0, 2.0, 3.0], [0.3, -0.5, 1.0]),
    "near the intermediate axis": ([1.0, 2.0, 3.0], [0.01, 1.0, 0.01]),
    "flat plate (1, 5, 6)": ([1.0, 5.0, 6.0], [1.0, 0.5, 0.2]),
    "rod (0.1, 1, 1.05)": ([0.1, 1.0, 1.05], [1.0, 1.0, 1.0]),
    "full tensor": ([[2, 0.3, 0.1], [0.3, 1.5, -0.2], [0.1, -0.2, 1]], [0.4, 1.0, -0.7]),
}


def best(f: Callable[[], object], repeat: int = 5) -> float:
    """Fastest of ``repeat`` runs, in milliseconds."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return 1e3 * min(times)


def figure_1() -> None:
    k = np.arange(11)
    first = np.stack([np.cos(k * PI / 10), np.sin(k * PI / 10), 0 * k], axis=1)
    second = np.stack([-np.cos(k * PI / 10), 0 * k, np.sin(k * PI / 10)], axis=1)
    expected = np.concatenate([first, second[1:]])
    for method in ("quaternion", "matrix"):
        frames = trajectory([[1.0, 0, 0]], [[0, 0, PI / 10], [0, PI / 10, 0]], [10, 10],
                            [False, False], method=method)  # fmt: skip
        print(f"figure 1, {method:<10}  max error {np.abs(frames[:, 0] - expected).max():.1e}")


def conservation() -> None:
    print("\n10,000 steps at dt = 1 % of 2π/|ω|    max rel. error of world L, of energy")
    for name, (inertia, omega) in BODIES.items():
        dt = 0.01 * 2 * PI / float(np.linalg.norm(omega))
        r = rigid_body.simulate(inertia, quaternion.identity(), omega, dt, 10_000)
        L, E = r.momentum, r.energy
        dL = np.linalg.norm(L - L[0], axis=1).max() / np.linalg.norm(L[0])
        dE = np.abs(E / E[0] - 1).max()
        print(f"  {name:<32} {dL:.1e}   {dE:.1e}")


def body(steps: int, every: int, to: list[str]) -> dict[str, Any]:
    return {"inertia": [1, 2, 3], "omega": OMEGA.tolist(), "dt": DT, "steps": steps,
            "every": every, "to": to}  # fmt: skip


CASES = [
    (10_000, 1, ["quaternion"]),
    (10_000, 1, ["quaternion", "matrix", "cardan", "euler", "axis_angle", "rotation_vector"]),
    (10_000, 100, ["quaternion"]),
    (100_000, 1000, ["quaternion"]),
]


def timings() -> None:
    q0 = quaternion.identity()
    print("\ncore rigid_body.simulate, I = (1, 2, 3)")
    for steps in (10_000, 100_000):
        ms = best(lambda: rigid_body.simulate([1, 2, 3], q0, OMEGA, DT, steps))  # noqa: B023
        print(f"  {steps:>7} steps  {ms:7.1f} ms")

    with TestClient(create_app(Settings(access_log=False))) as client:
        print("\nPOST /v1/rigid-body in-process (ASGI TestClient): steps, every, forms, size")
        for steps, every, to in CASES:
            b = body(steps, every, to)
            size = len(client.post("/v1/rigid-body", json=b).content)
            ms = best(lambda: client.post("/v1/rigid-body", json=b))  # noqa: B023
            print(f"  {steps:>7} {every:>5} {len(to)} {size / 1e6:6.2f} MB  {ms:7.1f} ms")

    port = free_port()
    with server(port), httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=60) as http:
        print(f"\nPOST /v1/rigid-body over HTTP to uvicorn (127.0.0.1:{port})")
        for steps, every, to in CASES:
            b = body(steps, every, to)
            size = len(http.post("/v1/rigid-body", json=b).content)
            ms = best(lambda: http.post("/v1/rigid-body", json=b))  # noqa: B023
            print(f"  {steps:>7} {every:>5} {len(to)} {size / 1e6:6.2f} MB  {ms:7.1f} ms")


def main(argv: list[str] | None = None) -> None:
    figure_1()
    conservation()
    timings()


if __name__ == "__main__":
    main()
