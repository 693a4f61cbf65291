"""Point sets through the client: 10 points go as JSON, 100,000 as .npy, and either way the
answer equals the service's JSON answer to the same request, sync and async. The requests the
client really sends are recorded with httpx event hooks."""

from __future__ import annotations

import asyncio
from functools import cache
from typing import Any

import httpx
import numpy as np
import pytest
from rotation_client import BINARY_THRESHOLD, AsyncClient, Client, axis_angle, cardan, quaternions
from rotation_client import srt as srt_transform

from ..servers import Server
from .conftest import require
from .support import raw, same

ROTATION = cardan(0.1, -0.2, 0.3)
TRANSFORM = srt_transform(axis_angle([1, 2, 3], 0.7), scale=[1, 2, 3], translation=[4, 5, 6])
OPERATIONS: dict[str, tuple[str, str, dict[str, Any]]] = {
    "rotate": ("rotate", "/v1/rotate", {"rotation": ROTATION, "unit": "rad"}),
    "apply": ("apply", "/v1/transform/apply", {"transform": TRANSFORM}),
    "slerp": ("slerp", "/v1/slerp", {"start": ROTATION, "end": cardan(1, 2, 3), "frames": 2,
                                     "to": ["quaternion", "matrix"]}),
}  # fmt: skip


@cache
def points(n: int) -> np.ndarray:
    return np.random.default_rng(n).uniform(-10, 10, size=(n, 3))


@cache
def expected(base: str, operation: str, n: int) -> Any:
    _, path, fields = OPERATIONS[operation]
    return raw(base, path, {**fields, "points": points(n).tolist()})


class Recorder:
    """The (path, Content-Type, Accept) of every request a client sends."""

    def __init__(self) -> None:
        self.sent: list[tuple[str, str, str]] = []

    def __call__(self, request: httpx.Request) -> None:
        self.sent.append(
            (request.url.path, request.headers["content-type"], request.headers["accept"])
        )

    async def async_hook(self, request: httpx.Request) -> None:
        self(request)


def call(mode: str, base: str, method: str, recorder: Recorder, **kwargs: Any) -> Any:
    if mode == "sync":
        with Client(base) as client:
            client.http.event_hooks["request"] = [recorder]
            return getattr(client, method)(**kwargs)

    async def run() -> Any:
        async with AsyncClient(base) as client:
            client.http.event_hooks["request"] = [recorder.async_hook]
            return await getattr(client, method)(**kwargs)

    return asyncio.run(run())


JSON = "application/json"
NPY = "application/x-npy"


@pytest.mark.parametrize("mode", ["sync", "async"])
@pytest.mark.parametrize("n", [10, 100_000])
@pytest.mark.parametrize("operation", list(OPERATIONS))
def test_points_answer_equals_the_json_answer(
    server: Server, mode: str, n: int, operation: str
) -> None:
    method, path, fields = OPERATIONS[operation]
    recorder = Recorder()
    answer = call(mode, server.base, method, recorder, **fields, points=points(n))
    same(answer, expected(server.base, operation, n))
    if n < BINARY_THRESHOLD:
        assert recorder.sent == [(path, JSON, JSON)]
    elif operation == "slerp":  # the points' rows as one array, the rest as JSON
        assert recorder.sent == [(path, NPY, NPY), (path, JSON, JSON)]
    else:
        assert recorder.sent == [(path, NPY, NPY)]


@pytest.mark.parametrize("n", [BINARY_THRESHOLD - 1, BINARY_THRESHOLD])
def test_binary_from_the_threshold(server: Server, n: int) -> None:
    recorder = Recorder()
    answer = call("sync", server.base, "rotate", recorder, rotation=ROTATION, points=points(n))
    same(answer, expected(server.base, "rotate", n))
    media = NPY if n >= BINARY_THRESHOLD else JSON
    assert recorder.sent == [("/v1/rotate", media, media)]


def test_binary_answers_are_writable_arrays(server: Server) -> None:
    with Client(server.base, binary_threshold=0) as client:
        rotated = client.rotate(rotation=ROTATION, points=points(10))["points"]
    rotated[0] = 0.0  # a view of the answer's bytes would be read-only


@pytest.mark.parametrize(
    ("frames", "n", "sent"),
    [
        # few rows: one JSON exchange
        (3, 10, [(JSON, JSON)]),
        # many points, few rows out: a binary body, a JSON answer
        (2, 100, [(NPY, JSON)]),
        # many rows of few points each: the rotations are most of the answer, JSON
        (1000, 4, [(JSON, JSON)]),
        # many rows of enough points: the rows as one array beside a JSON request
        (300, 8, [(JSON, NPY), (JSON, JSON)]),
        (40, 64, [(NPY, NPY), (JSON, JSON)]),
    ],
)
def test_slerp_transport_by_size(
    server: Server, frames: int, n: int, sent: list[tuple[str, str]]
) -> None:
    fields = {"start": ROTATION, "end": cardan(1, 2, 3), "frames": frames, "to": ["quaternion"]}
    recorder = Recorder()
    answer = call("sync", server.base, "slerp", recorder, **fields, points=points(n))
    same(answer, raw(server.base, "/v1/slerp", {**fields, "points": points(n).tolist()}))
    assert [s[1:] for s in recorder.sent] == sent


def test_slerp_split_problem_is_the_services(server: Server) -> None:
    """A problem in a binary exchange is raised like any other (here a NaN point)."""
    from rotation_client import ProblemError

    bad = points(100_000).copy()
    bad[5, 1] = np.nan
    with Client(server.base) as client, pytest.raises(ProblemError) as caught:
        client.slerp(start=ROTATION, end=ROTATION, frames=2, points=bad)
    assert caught.value.status == 422
    assert caught.value.errors[0]["loc"] == ["body", "points", 5]


@pytest.mark.parametrize("threshold", [None, 0])
def test_binary_threshold_option(server: Server, threshold: int | None) -> None:
    """``binary_threshold=None`` keeps JSON for any size, 0 sends even 10 points as .npy."""
    recorder = Recorder()
    with Client(server.base, binary_threshold=threshold) as client:
        client.http.event_hooks["request"] = [recorder]
        answer = client.rotate(rotation=ROTATION, points=points(10))
    same(answer, expected(server.base, "rotate", 10))
    media = JSON if threshold is None else NPY
    assert recorder.sent == [("/v1/rotate", media, media)]


def test_points_that_are_not_an_array_go_as_json_and_the_service_judges(server: Server) -> None:
    from rotation_client import ProblemError

    with Client(server.base, binary_threshold=0) as client, pytest.raises(ProblemError) as caught:
        client.rotate(rotation=ROTATION, points=[[1, 2, 3], [4, 5]])
    assert caught.value.status == 422
    assert caught.value.errors[0]["loc"][:3] == ["body", "points", 1]


def test_quaternion_batches_to_convert(server: Server, openapi: dict[str, Any]) -> None:
    """A large ``quaternions(...)`` batch goes to convert as an (N, 4) .npy body where the
    server takes one; a server without that transport answers 415 and gets JSON from then on.
    Either way the answer is the JSON answer."""
    q = np.random.default_rng(3).normal(size=(200, 4))
    listed = [{"type": "quaternion", "w": w, "x": x, "y": y, "z": z} for w, x, y, z in q.tolist()]
    want = raw(server.base, "/v1/convert", {"rotations": listed, "to": ["quaternion"]})
    binary = NPY in openapi["paths"]["/v1/convert"]["post"]["requestBody"]["content"]
    recorder = Recorder()
    with Client(server.base) as client:
        client.http.event_hooks["request"] = [recorder]
        for _ in range(2):
            same(client.convert(rotations=quaternions(q, order="wxyz"), to="quaternion"), want)
    if binary:
        assert [s[1] for s in recorder.sent] == [NPY, NPY]
    else:
        assert [s[1] for s in recorder.sent] == [NPY, JSON, JSON]


def test_request_fields_too_long_for_the_url_keep_the_body_json(server: Server) -> None:
    """100 points would go as .npy, but 1,000 slerp `times` beside them would not fit in the
    URL: the body stays JSON (the answer's rows still come as one array)."""
    fields = {"start": ROTATION, "end": cardan(1, 2, 3), "to": ["quaternion"],
              "times": np.linspace(0, 1, 1000).tolist()}  # fmt: skip
    recorder = Recorder()
    answer = call("sync", server.base, "slerp", recorder, **fields, points=points(100))
    same(answer, raw(server.base, "/v1/slerp", {**fields, "points": points(100).tolist()}))
    assert [s[1:] for s in recorder.sent] == [(JSON, NPY), (JSON, JSON)]


def test_large_request_fields_go_as_json(server: Server, openapi: dict[str, Any]) -> None:
    """Beside a binary body the other fields travel in the URL; too long for that (here 300
    rotations of an element-wise rotate, API v1 part 2), they all go as JSON."""
    schema = openapi["components"]["schemas"]["RotateRequest"]
    if "rotations" not in schema["properties"]:
        pytest.skip("the server's /v1/rotate has no `rotations` (API v1 part 2)")
    require(openapi, "/v1/rotate")
    rotations = [cardan(0.01 * i, 0, 0) for i in range(300)]
    recorder = Recorder()
    with Client(server.base) as client:
        client.http.event_hooks["request"] = [recorder]
        answer = client.rotate(rotations=rotations, points=points(300))
    same(answer, raw(server.base, "/v1/rotate",
                     {"rotations": rotations, "points": points(300).tolist()}))  # fmt: skip
    assert recorder.sent == [("/v1/rotate", JSON, JSON)]
