"""Pictures of point paths: a standalone SVG of the frames' points, like the design document's
figure 1 (a point turned ten times about Z and then ten times about Y).

Each point is drawn as one polyline through its positions frame after frame, with a marker per
frame that fades from dark (the first frame) to light (the last), as figure 1 does. The view is
the oblique projection of figure 1 (R's ``scatterplot3d``): the screen's right and up are the
viewer's, and the depth axis recedes up and to the right. Where the coordinates' axes point
comes from the response's conventions (``output_axes``, else ``output_handedness``: left is RUF,
right is RUB), so a left-handed z goes into the picture and a right-handed z comes out of it,
and the caption says which.

The answer is bounded whatever the request: at most :data:`MAX_PATHS` paths and
:data:`MAX_VERTICES` vertices are drawn (longer paths are thinned evenly, first and last frame
kept) and at most :data:`MAX_MARKERS` markers; the caption says what was left out. Drawing
figure 1 takes about 1 ms, the largest picture 30-60 ms on a shared 2-core machine (in the
thread pool, like every picture), at most about 400 KiB.

Why not a plotting library: the picture is a few polylines through projected points, which the
standard library's ElementTree writes (and escapes) directly. Measured side by side
(``./dev bench svg``): matplotlib's mplot3d, the well-kept 3-D plotting library, takes 60-100 ms
for figure 1 (about 100x) and 0.5 s at the caps, and 0.2 s to import in every worker; drawsvg,
a maintained SVG writer, is as fast for figure 1 but slower at the caps, and would be a
dependency for what ElementTree already does.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core import Array, axes
from .errors import ApiError, item
from .routing import Rendering

MEDIA_TYPE = "image/svg+xml"
MAX_PATHS = 64
MAX_VERTICES = 20_000
MAX_MARKERS = 1_000
MAX_LEGEND = 8

WIDTH, HEIGHT = 640, 560  # the plot above, the caption below
PLOT_HEIGHT = 450
MARGIN = 36
DEPTH_ANGLE = math.radians(30)  # of the receding depth axis on the page
DEPTH_SCALE = 0.6  # its foreshortening
# Tableau 10: distinguishable colours, also in print
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf")  # fmt: skip
WORDS = {"R": "right", "L": "left", "U": "up", "D": "down", "F": "away from you",
         "B": "towards you"}  # fmt: skip


def frame_points(payload: Any) -> Array | None:
    """The (frames, points, 3) array of an answer's point paths, or None if it has none:
    ``frames`` as that array (trajectory), or frames that each carry ``points`` (slerp,
    keyframes)."""
    frames = payload.get("frames") if isinstance(payload, dict) else None
    if isinstance(frames, np.ndarray) and frames.ndim == 3:
        return frames
    if (
        isinstance(frames, list)
        and frames
        and all(isinstance(f, dict) and "points" in f for f in frames)
    ):
        return np.stack([np.asarray(f["points"], dtype=np.float64) for f in frames])
    return None


def not_acceptable() -> ApiError:
    msg = (
        "image/svg+xml draws the paths of points, and this request has none: send `points`, "
        "or accept application/json"
    )
    return ApiError("not-acceptable", msg, [item(("header", "accept"), msg, "not_acceptable")])


def render(payload: Any) -> bytes:
    """The SVG picture of the point paths in ``payload`` (406 problem if it has none)."""
    paths = frame_points(payload)
    if paths is None or paths.shape[0] == 0 or paths.shape[1] == 0:
        raise not_acceptable()
    conventions = payload.get("conventions", {})
    letters = (
        conventions.get("output_axes")
        or axes.HANDEDNESS_AXES[conventions.get("output_handedness", "left")]
    )
    return draw(paths, letters, _frame_labels(payload["frames"]))


def _frame_labels(frames: Any) -> list[str] | None:
    """'t = 0.5' or 'time = 2' for frames that carry one, else None (frame numbers)."""
    if isinstance(frames, list) and frames and isinstance(frames[0], dict):
        for key, name in (("t", "t"), ("time", "time")):
            if key in frames[0]:
                return [f"{name} = {f[key]:.4g}" for f in frames]
    return None


def _thin(count: int, keep: int) -> NDArray[np.intp]:
    """At most ``keep`` evenly spread indices of ``count``, the first and last included."""
    if count <= keep:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, max(keep, 2)).round().astype(np.intp))


def _fmt(v: float) -> str:
    return f"{v:.3g}" if v else "0"  # no "-0"


def el(parent: ET.Element, tag: str, text: str | None = None, **attrs: object) -> ET.Element:
    """A child element; attribute names in snake_case become SVG's kebab-case (font_size ->
    font-size), floats are written to 0.1 px."""
    element = ET.SubElement(parent, tag, {
        k.replace("_", "-"): f"{v:.1f}" if isinstance(v, float) else str(v)
        for k, v in attrs.items()
    })  # fmt: skip
    element.text = text
    return element


def draw(paths: Array, letters: str, labels: list[str] | None = None) -> bytes:
    """Draw ``paths`` (frames, points, 3), given in the axis system ``letters`` (e.g. "RUF")."""
    n_frames, n_points = paths.shape[:2]
    drawn_points = min(n_points, MAX_PATHS)
    frames = _thin(n_frames, max(2, MAX_VERTICES // drawn_points))
    data = paths[frames][:, :drawn_points]  # (drawn frames, drawn points, 3)
    markers = _thin(len(frames), max(2, MAX_MARKERS // drawn_points))
    name = [labels[f] if labels else f"frame {f}" for f in frames.tolist()]

    # coordinates -> the viewer's (right, up, back) -> the page (right, up); "back" comes
    # towards the viewer, down and to the left, as figure 1's depth axis recedes up and right
    page = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    page[2] = -DEPTH_SCALE * np.array([math.cos(DEPTH_ANGLE), math.sin(DEPTH_ANGLE)])
    projection = axes.frame(letters).T @ page  # (3, 2): coordinate axis -> page vector
    farthest = float(np.abs(data).max())
    data = data / (farthest or 1.0)  # drawn in units of the farthest coordinate: no overflow
    reach = 1.15
    tips = np.eye(3) * reach
    # the negative halves of the axes only as far as the points go (at least a quarter)
    tails = -np.diag(np.maximum(0.25 * reach, -1.15 * data.reshape(-1, 3).min(axis=0)))
    xy = data @ projection
    corners = np.concatenate([xy.reshape(-1, 2), tips @ projection, tails @ projection])
    low, high = corners.min(axis=0), corners.max(axis=0)
    span = np.maximum(high - low, 1e-300)
    scale = min((WIDTH - 2 * MARGIN) / span[0], (PLOT_HEIGHT - 2 * MARGIN) / span[1])
    centre = (low + high) / 2

    def to_page(p: Array) -> Array:  # SVG's y grows downwards
        out: Array = (p - centre) * scale * np.array([1.0, -1.0]) + (WIDTH / 2, PLOT_HEIGHT / 2)
        return out

    svg = ET.Element("svg", xmlns="http://www.w3.org/2000/svg", width=str(WIDTH),
                     height=str(HEIGHT), viewBox=f"0 0 {WIDTH} {HEIGHT}", role="img")  # fmt: skip
    svg.set("font-family", "sans-serif")
    svg.set("font-size", "13")
    what = f"{n_points} point path{'s' * (n_points != 1)} over {n_frames} frames"
    el(svg, "title", what)
    el(svg, "rect", width="100%", height="100%", fill="white")
    arrow = el(el(svg, "defs"), "marker", id="arrow", viewBox="0 0 10 10", refX=9, refY=5,
               markerWidth=7, markerHeight=7, orient="auto-start-reverse")  # fmt: skip
    el(arrow, "path", d="M 0 0 L 10 5 L 0 10 z", fill="#444")

    # the coordinate axes through the origin: the negative half dashed, labelled at the tip
    o = to_page(np.zeros(2))
    for i, axis in enumerate("xyz"):
        plus, minus = to_page(tips[i] @ projection), to_page(tails[i] @ projection)
        el(svg, "line", x1=minus[0], y1=minus[1], x2=o[0], y2=o[1], stroke="#bbb",
           stroke_dasharray="4 3")  # fmt: skip
        el(svg, "line", x1=o[0], y1=o[1], x2=plus[0], y2=plus[1], stroke="#444",
           marker_end="url(#arrow)")  # fmt: skip
        at = plus + 14 * (plus - o) / max(float(np.hypot(*(plus - o))), 1e-9)
        el(svg, "text", axis, x=at[0], y=at[1] + 4.0, fill="#222", text_anchor="middle",
           font_style="italic", font_size=15)  # fmt: skip

    # a polyline per point, and its markers from dark (first frame) to light (last)
    fade = np.linspace(1.0, 0.25, len(markers)).tolist()
    for j in range(drawn_points):
        colour = PALETTE[j % len(PALETTE)]
        points = to_page(xy[:, j])
        group = el(svg, "g", fill=colour, stroke=colour)
        el(group, "title", f"point {j + 1}")
        el(group, "polyline", fill="none", stroke_width=1.5,
           points=" ".join(f"{x:.1f},{y:.1f}" for x, y in points.tolist()))  # fmt: skip
        for k, (m, opacity) in enumerate(zip(markers.tolist(), fade, strict=True)):
            where = ", ".join(_fmt(c) for c in paths[frames[m], j].tolist())
            r = 5 if k == 0 else 3.5
            marker = el(group, "circle", cx=points[m][0], cy=points[m][1], r=r, stroke="none",
                        fill_opacity=f"{opacity:.2f}")  # fmt: skip
            el(marker, "title", f"point {j + 1}, {name[m]}: ({where})")
        if j == 0:  # name the first and last frame (once if they are in the same place)
            ends = [(points[0], name[0]), (points[-1], name[-1])]
            if np.hypot(*(points[0] - points[-1])) < 24:
                ends = [(points[0], f"{name[0]}, {name[-1]}")]
            for (x, y), text in ends:  # on the inner side of the point, so it stays inside
                inward = x <= WIDTH / 2
                el(svg, "text", text, x=x + (8.0 if inward else -8.0), y=y - 8.0, fill="#222",
                   font_size=11, text_anchor="start" if inward else "end")  # fmt: skip

    # the caption: what is drawn, in which axes, and what was left out
    lines = [what + f"; the first frame dark, then lighter. Farthest coordinate: {_fmt(farthest)}."]
    words = ", ".join(f"{n} {WORDS[c]}" for n, c in zip("xyz", letters, strict=True))
    lines.append(f"Axes {letters} ({axes.handedness(letters)}-handed): {words}.")
    left_out = []
    if drawn_points < n_points:
        left_out.append(f"the first {drawn_points} of {n_points} paths")
    if len(frames) < n_frames:
        left_out.append(f"{len(frames)} of {n_frames} frames, evenly spaced")
    if len(markers) < len(frames):
        left_out.append(f"markers on {len(markers)} of them")
    if left_out:
        lines.append("Drawn: " + "; ".join(left_out) + ".")
    y = PLOT_HEIGHT + 8
    for line in lines:
        y += 18
        el(svg, "text", line, x=MARGIN, y=y, fill="#222")
    x, y = MARGIN, y + 24
    for j in range(min(drawn_points, MAX_LEGEND)):  # the legend: each path's first point
        start = "(" + ", ".join(_fmt(c) for c in paths[0, j].tolist()) + ")"
        el(svg, "circle", cx=x + 5, cy=y - 4, r=5, fill=PALETTE[j % len(PALETTE)])
        el(svg, "text", start, x=x + 14, y=y, fill="#222")
        x += 24 + 7 * len(start)
        if x > WIDTH - 120:
            x, y = MARGIN, y + 18
    if drawn_points > MAX_LEGEND:
        el(svg, "text", f"+ {drawn_points - MAX_LEGEND} more", x=x, y=y, fill="#777")
    out: bytes = ET.tostring(svg, encoding="utf-8", xml_declaration=True)
    return out


DOC = """

**Pictures.** `Accept: image/svg+xml` answers a standalone SVG picture of the point paths instead
of JSON: one polyline per point through its positions frame after frame, with a marker per frame
that fades from the first frame to the last, over the labelled x, y and z axes of the response's
coordinate system (a left-handed z goes into the picture), like the design document's figure 1.
At most 64 paths and 20,000 vertices are drawn (longer paths evenly thinned; the caption says
so). A request without points gets a 406 problem (`not-acceptable`).
"""

#: ``@serving(renderings=(POINT_PATHS,))``: the SVG picture of an answer's point paths
POINT_PATHS = Rendering(MEDIA_TYPE, render, DOC)
