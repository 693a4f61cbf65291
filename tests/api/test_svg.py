"""Pictures of point paths: ``Accept: image/svg+xml`` on /v1/trajectory, /v1/slerp and
/v1/keyframes answers a standalone SVG of the points' paths (406 without points); any other
Accept keeps the JSON answer."""

from __future__ import annotations

import io
import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from service.api import svg
from service.api.routes.motion import FIGURE_1
from service.api.schemas.interpolation import KeyframesRequest

from ..helpers import problem

ROOT = Path(__file__).resolve().parents[2]
NS = {"svg": "http://www.w3.org/2000/svg"}
SVG = {"accept": "image/svg+xml"}
Z90 = {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90}
SLERP = {"unit": "deg", "start": {"type": "cardan", "angles": [0, 0, 0]}, "end": Z90, "frames": 5}
KEYS = [
    {"time": 0, "rotation": {"type": "cardan", "angles": [0, 0, 0]}},
    {"time": 1, "rotation": {"type": "cardan", "angles": [0, 0, 1]}},
]


def picture(response: Any) -> ET.Element:
    """The parsed SVG of a 200 picture answer."""
    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == "image/svg+xml"
    assert response.headers["vary"] == "Accept"
    root = ET.fromstring(response.content)
    assert root.tag == "{http://www.w3.org/2000/svg}svg"  # standalone: it carries its xmlns
    assert response.content.startswith(b"<?xml")
    return root


def polylines(root: ET.Element) -> list[np.ndarray]:
    """Each path's vertices on the page, (n, 2)."""
    return [
        np.array([[float(v) for v in pair.split(",")] for pair in line.get("points", "").split()])
        for line in root.iterfind(".//svg:polyline", NS)
    ]


def markers(root: ET.Element) -> list[ET.Element]:
    return list(root.iterfind(".//svg:g/svg:circle", NS))


def texts(root: ET.Element) -> list[str]:
    return [t.text or "" for t in root.iterfind(".//svg:text", NS)]


def test_figure_1_as_a_picture(client: TestClient) -> None:
    frames = np.array(client.post("/v1/trajectory", json=FIGURE_1).json()["frames"])
    r = client.post("/v1/trajectory", json=FIGURE_1, headers=SVG)
    root = picture(r)
    assert r.headers["x-conventions"].startswith('{"preset":"dxlib"')
    (line,) = polylines(root)
    assert line.shape == (21, 2)  # one vertex per frame
    assert len(markers(root)) == 21
    assert {"x", "y", "z"} <= set(texts(root))  # labelled axes
    assert any("RUF (left-handed)" in t and "z away from you" in t for t in texts(root))
    # each marker names its frame and the frame's point
    first = markers(root)[5].find("svg:title", NS)
    assert first is not None and first.text is not None
    x, y, z = frames[5, 0]
    assert first.text == f"point 1, frame 5: ({x:.3g}, {y:.3g}, {z:.3g})".replace("-0,", "0,")
    assert np.allclose(line[0], line[-1], atol=0.1)  # figure 1 comes back to its start


def projection(frames: np.ndarray, line: np.ndarray) -> np.ndarray:
    """The linear map (3 x 2, plus an offset) that takes the points to the page, fitted; the
    picture is a parallel projection only if it fits exactly."""
    design = np.hstack([frames, np.ones((len(frames), 1))])
    fit, *_ = np.linalg.lstsq(design, line, rcond=None)
    assert np.abs(design @ fit - line).max() < 0.1  # rounding to 0.1 px
    out: np.ndarray = fit[:3]
    return out


@pytest.mark.parametrize(("handedness", "z_right", "z_up"), [("left", 1, 1), ("right", -1, -1)])
def test_the_projection_follows_the_handedness(
    client: TestClient, handedness: str, z_right: int, z_up: int
) -> None:
    """x right, y up; a left-handed z goes into the picture (drawn up and to the right, as in
    figure 1), a right-handed z comes out of it (down and to the left)."""
    body = {**FIGURE_1, "handedness": handedness}
    frames = np.array(client.post("/v1/trajectory", json=body).json()["frames"])[:, 0]
    (line,) = polylines(picture(client.post("/v1/trajectory", json=body, headers=SVG)))
    P = projection(frames, line)
    scale = P[0, 0]  # pixels per unit; the rest to the 0.1 px rounding
    assert scale > 100 and abs(P[0, 1]) < 0.01 * scale  # x: right
    assert P[1, 1] == pytest.approx(-scale, rel=0.01) and abs(P[1, 0]) < 0.01 * scale  # y: up
    assert np.sign(P[2, 0]) == z_right and np.sign(-P[2, 1]) == z_up
    assert abs(P[2, 0]) > 0.2 * scale and abs(P[2, 1]) > 0.2 * scale  # receding at an angle


def test_output_handedness_decides_the_axes_drawn(client: TestClient) -> None:
    body = {**FIGURE_1, "handedness": "left", "output_handedness": "right"}
    root = picture(client.post("/v1/trajectory", json=body, headers=SVG))
    assert any("RUB (right-handed)" in t and "z towards you" in t for t in texts(root))


def test_slerp_with_points(client: TestClient) -> None:
    body = {**SLERP, "points": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
    root = picture(client.post("/v1/slerp", json=body, headers=SVG))
    lines = polylines(root)
    assert [len(v) for v in lines] == [5, 5, 5]
    assert len(markers(root)) == 15
    assert "t = 0, t = 1" not in texts(root) and {"t = 0", "t = 1"} <= set(texts(root))


def test_slerp_with_binary_points_answers_a_picture(client: TestClient) -> None:
    buffer = io.BytesIO()
    np.save(buffer, np.array([[1.0, 0, 0]]))
    r = client.post(
        "/v1/slerp",
        content=buffer.getvalue(),
        params={"request": json.dumps(SLERP)},
        headers={"content-type": "application/x-npy", **SVG},
    )
    assert len(polylines(picture(r))) == 1


@pytest.mark.parametrize(
    ("path", "body"),
    [("/v1/slerp", SLERP), ("/v1/keyframes", {"keys": KEYS, "times": [0, 0.5, 1]})],
)
def test_without_points_there_is_nothing_to_draw(
    client: TestClient, path: str, body: dict[str, Any]
) -> None:
    out = problem(client.post(path, json=body, headers=SVG), 406, "not-acceptable")
    assert out["errors"][0]["loc"] == ["header", "accept"]
    assert "points" in out["detail"]
    assert client.get("/problems/not-acceptable").json()["status"] == 406


def test_empty_points_are_nothing_to_draw(client: TestClient) -> None:
    r = client.post("/v1/slerp", json={**SLERP, "points": []}, headers=SVG)
    problem(r, 406, "not-acceptable")


def test_a_bad_request_is_its_problem_first(client: TestClient) -> None:
    r = client.post("/v1/trajectory", json={**FIGURE_1, "steps": []}, headers=SVG)
    problem(r, 422, "validation-error")


@pytest.mark.skipif(
    "points" not in KeyframesRequest.model_fields,
    reason="/v1/keyframes has no `points` yet (issue 12 adds them); its picture is enabled and "
    "drawn from frames that carry points, like slerp's",
)
def test_keyframes_with_points(client: TestClient) -> None:
    body = {"keys": KEYS, "times": [0, 0.25, 0.5, 1], "points": [[1, 0, 0], [0, 1, 0]]}
    root = picture(client.post("/v1/keyframes", json=body, headers=SVG))
    assert [len(v) for v in polylines(root)] == [4, 4]
    assert {"time = 0", "time = 1"} <= set(texts(root))


@pytest.mark.parametrize(
    "accept",
    ["", "application/json", "*/*", "image/svg+xml;q=0, application/json",
     "application/json, image/svg+xml"],
)  # fmt: skip
def test_any_other_accept_keeps_the_json_answer(client: TestClient, accept: str) -> None:
    expected = client.post("/v1/trajectory", json=FIGURE_1).json()
    headers = {"accept": accept} if accept else {}
    r = client.post("/v1/trajectory", json=FIGURE_1, headers=headers)
    assert r.headers["content-type"] == "application/json"
    assert r.json() == expected


def test_pictures_are_bounded(client: TestClient) -> None:
    """At the limits (10,000 frames x 99 points) the picture is capped: 64 paths, 20,000
    vertices, 1,000 markers, and the caption says so."""
    body = {
        "points": np.random.default_rng(1).normal(size=(99, 3)).tolist(),
        "steps": [{"rotation": {"type": "axis_angle", "axis": [1, 1, 1], "angle": 0.01},
                   "repeat": 9_999}],
    }  # fmt: skip
    r = client.post("/v1/trajectory", json=body, headers=SVG)
    root = picture(r)
    lines = polylines(root)
    assert len(lines) == svg.MAX_PATHS
    assert sum(len(v) for v in lines) <= svg.MAX_VERTICES
    assert len(markers(root)) <= svg.MAX_MARKERS
    assert len(r.content) < 1_000_000
    caption = " ".join(texts(root))
    assert "the first 64 of 99 paths" in caption and "of 10000 frames" in caption


def test_pictures_are_documented_as_a_second_media_type(client: TestClient) -> None:
    spec = client.get("/openapi.json").json()
    for path in ("/v1/trajectory", "/v1/slerp", "/v1/keyframes"):
        op = spec["paths"][path]["post"]
        assert next(iter(op["responses"]["200"]["content"])) == "application/json"
        assert "image/svg+xml" in op["responses"]["200"]["content"]
        assert "406" in op["responses"]
        assert "image/svg+xml" in op["description"]
    for path in ("/v1/convert", "/v1/rotate", "/v1/motion"):
        assert "image/svg+xml" not in str(spec["paths"][path]["post"]["responses"])


NUMBER = re.compile(r"-?\d+(\.\d+)?")


@given(
    arrays(
        np.float64,
        st.tuples(st.integers(1, 12), st.integers(1, 4), st.just(3)),
        elements=st.floats(-1e308, 1e308, allow_nan=False),
    ),
    st.sampled_from(["RUF", "RUB", "FLU", "RDF"]),
)
def test_any_finite_paths_give_a_valid_picture(paths: np.ndarray, letters: str) -> None:
    root = ET.fromstring(svg.draw(paths, letters))
    for element in root.iter():
        for name in ("x", "y", "cx", "cy", "x1", "y1", "x2", "y2"):
            value = element.get(name)
            if value is not None:
                assert NUMBER.fullmatch(value), (name, value)
    for line in polylines(root):
        assert np.isfinite(line).all() and (np.abs(line) < 1e4).all()


def test_the_readme_picture_is_the_services(client: TestClient) -> None:
    """The README's SVG example, sent as written: its answer is the committed picture."""
    readme = (ROOT / "README.md").read_text().splitlines()
    (line,) = [x for x in readme if x.startswith("$ curl") and "image/svg+xml" in x]
    match = re.search(r"http://127\.0\.0\.1:8000(\S+) .*-d '([^']*)' -o (\S+)$", line)
    assert match is not None, line
    path, data, output = match.groups()
    r = client.post(path, content=data, headers={"content-type": "application/json", **SVG})
    picture(r)
    committed = ROOT / "docs" / "images" / output
    assert r.content == committed.read_bytes(), f"{committed} is stale: run the README's command"
