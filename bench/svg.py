"""The SVG pictures of point paths: how long they take and how large they are, by the service's
renderer (ElementTree) and, side by side in the same run when they are installed, by
matplotlib's mplot3d and by drawsvg drawing the same polylines and markers.

Neither library is a dependency; to compare, install them into the venv first
(``.venv/bin/pip install matplotlib drawsvg``).
"""

from __future__ import annotations

import importlib.util
import io
import subprocess
import sys
from collections.abc import Callable

import numpy as np
from fastapi.testclient import TestClient

from service.api import svg
from service.api.routes.motion import FIGURE_1
from service.config import Settings
from service.main import create_app

from .motion import best


def cases() -> dict[str, np.ndarray]:
    """figure 1 (21 frames, 1 point), and pictures at the renderer's caps."""
    k = np.arange(11) * np.pi / 10
    first = np.stack([np.cos(k), np.sin(k), 0 * k], axis=1)
    second = np.stack([-np.cos(k), 0 * k, np.sin(k)], axis=1)
    fig1 = np.concatenate([first, second[1:]])[:, None, :]
    t = np.linspace(0, 2 * np.pi, 10_001)
    ring = np.stack([np.cos(t), np.sin(t), np.sin(3 * t) / 3], axis=1)
    many = ring[:, None, :] * np.linspace(0.2, 1, 1000)[None, :, None]
    return {
        "figure 1: 21 frames x 1 point": fig1,
        "10,001 frames x 1 point": ring[:, None, :],
        "10,001 frames x 1,000 points": many,
    }


def thinned(paths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """What the service draws of ``paths``: the same vertices and markers for every renderer."""
    n = min(paths.shape[1], svg.MAX_PATHS)
    frames = svg._thin(paths.shape[0], max(2, svg.MAX_VERTICES // n))
    markers = svg._thin(len(frames), max(2, svg.MAX_MARKERS // n))
    return paths[frames][:, :n], markers


def with_matplotlib(paths: np.ndarray) -> bytes:
    # the object API (no pyplot state); imported by name: neither library is a dependency
    Figure = importlib.import_module("matplotlib.figure").Figure
    data, markers = thinned(paths)
    figure = Figure(figsize=(6.4, 5.6))
    ax = figure.add_subplot(projection="3d")
    for j in range(data.shape[1]):
        x, y, z = data[:, j].T
        ax.plot(x, z, y)
        ax.scatter(x[markers], z[markers], y[markers], alpha=0.6)
    ax.set_xlabel("x")
    ax.set_ylabel("z")
    ax.set_zlabel("y")
    out = io.BytesIO()
    figure.savefig(out, format="svg")
    return out.getvalue()


def with_drawsvg(paths: np.ndarray) -> bytes:
    drawsvg = importlib.import_module("drawsvg")
    data, markers = thinned(paths)
    xy = data[..., :2] + 0.3 * data[..., 2:3]  # the oblique projection, roughly
    drawing = drawsvg.Drawing(640, 560)
    for j in range(data.shape[1]):
        points = (xy[:, j] * 200 + 320).ravel().tolist()
        drawing.append(drawsvg.Lines(*points, fill="none", stroke="black"))
        for m in markers.tolist():
            drawing.append(drawsvg.Circle(*(xy[m, j] * 200 + 320).tolist(), 3.5))
    svg: str = drawing.as_svg()
    return svg.encode()


def import_time(module: str) -> float:
    """Milliseconds to import ``module`` in a fresh interpreter."""
    code = f"import time; t = time.perf_counter(); import {module}; print(time.perf_counter() - t)"
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return 1e3 * float(out.stdout)


def main(argv: list[str]) -> None:
    renderers: dict[str, Callable[[np.ndarray], bytes]] = {
        "service (ElementTree)": lambda p: svg.draw(p, "RUF")
    }
    others: dict[str, Callable[[np.ndarray], bytes]] = {
        "matplotlib": with_matplotlib,
        "drawsvg": with_drawsvg,
    }
    for module, render in others.items():
        if importlib.util.find_spec(module):
            renderers[module] = render
        else:
            print(f"({module} not installed: not compared)")
    print(f"{'picture':<32}{'renderer':<24}{'time':>10}{'size':>12}")
    for name, paths in cases().items():
        for label, render in renderers.items():
            ms = best(lambda r=render, p=paths: r(p), repeat=3)  # type: ignore[misc]
            size = len(render(paths))
            print(f"{name:<32}{label:<24}{ms:>8.1f} ms{size / 1024:>9.0f} KiB")
    print("\nimport in a fresh interpreter:")
    for module in ("xml.etree.ElementTree", *[m for m in renderers if "(" not in m]):
        print(f"  {module:<24}{import_time(module):>8.0f} ms")
    with TestClient(create_app(Settings(access_log=False))) as client:
        accept = {"accept": svg.MEDIA_TYPE}

        def picture() -> object:
            return client.post("/v1/trajectory", json=FIGURE_1, headers=accept)

        def answer() -> object:
            return client.post("/v1/trajectory", json=FIGURE_1)

        print("\n/v1/trajectory figure 1 in-process (TestClient):")
        print(f"  JSON {best(answer, 20):.2f} ms, SVG {best(picture, 20):.2f} ms")
