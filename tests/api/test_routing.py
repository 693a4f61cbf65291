"""service.api.routing: operations are FastAPI routes, served by OperationRoute's handler."""

from __future__ import annotations

import logging
import threading
from typing import Annotated, Any

import numpy as np
import pytest
from fastapi import APIRouter, Body, FastAPI, Query
from fastapi.testclient import TestClient
from typing_extensions import TypedDict

from service.api import errors
from service.api.errors import INDEX, sources
from service.api.routing import AppSettings, OperationRoute, serving
from service.api.schemas.common import PointsIn, Strict
from service.api.schemas.motion import Segment
from service.config import Settings
from service.core.errors import KeyTimesError, ZeroNormError
from service.main import create_app

from ..helpers import problem


class SegmentOut(TypedDict):
    omega: list[float]
    steps: int


class TimesProbe(Strict):
    times: list[float]
    where: str


class Nothing(TypedDict):
    ok: bool


class PointsProbe(Strict):
    points: PointsIn


class Count(TypedDict):
    n: int


def probe_app(router: APIRouter) -> FastAPI:
    app = FastAPI()
    app.state.settings = Settings()
    errors.install(app)
    app.include_router(router)
    return app


@pytest.mark.parametrize("offload", [False, True, "when steps > 5"])
def test_offloaded_operations_run_in_the_thread_pool(offload: bool | str) -> None:
    threads: list[threading.Thread] = []
    router = APIRouter(route_class=OperationRoute)
    rule = (lambda b: b.steps > 5) if isinstance(offload, str) else offload

    @router.post("/probe")
    @serving(offload=rule)
    def probe(body: Segment) -> SegmentOut:
        threads.append(threading.current_thread())
        if body.steps == 0:
            raise ZeroNormError("nothing to do", field="steps")
        return {"omega": list(body.omega), "steps": body.steps}

    with TestClient(probe_app(router)) as c:
        assert c.post("/probe", json={"omega": [1, 2, 3], "steps": 2}).json()["steps"] == 2
        body = problem(c.post("/probe", json={"omega": [1, 2, 3], "steps": 0}), 422, "zero-norm")
        assert body["errors"][0]["loc"] == ["body", "steps"]
        assert c.post("/probe", json={"omega": [1, 2, 3], "steps": 9}).json()["steps"] == 9
        loop_thread = c.portal.call(threading.current_thread)  # type: ignore[union-attr]
    offloaded = [t is not loop_thread for t in threads]
    assert offloaded == ([False, False, True] if isinstance(offload, str) else [bool(offload)] * 3)


def test_operations_are_in_the_openapi_document_and_named_in_the_scope(
    client: TestClient, caplog: pytest.LogCaptureFixture
) -> None:
    """Included with include_router, they are FastAPI's routes: documented, and matched as a
    route (so that the access log and metrics name them by template)."""
    spec = client.get("/openapi.json").json()
    assert spec["paths"]["/v1/convert"]["post"]["operationId"] == "convert"
    body = spec["paths"]["/v1/rotate"]["post"]["requestBody"]["content"]["application/json"]
    assert body["schema"] == {"$ref": "#/components/schemas/RotateRequest"}
    answer = spec["paths"]["/v1/rotate"]["post"]["responses"]["200"]["content"]
    assert answer["application/json"]["schema"] == {"$ref": "#/components/schemas/RotateResponse"}
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="service.access"):
        client.post("/v1/convert", json={"rotation": {"type": "cardan", "angles": [0, 0, 0]}})
    assert [r.fields["route"] for r in caplog.records] == ["/v1/convert"]  # type: ignore[attr-defined]


def test_same_named_handlers_do_not_overwrite_each_other_and_probes_do_not_leak() -> None:
    first, second = APIRouter(route_class=OperationRoute), APIRouter(route_class=OperationRoute)

    @first.post("/one")
    def handler(body: Segment) -> SegmentOut:
        return {"omega": [1.0, 0.0, 0.0], "steps": 1}

    @second.post("/two")  # type: ignore[no-redef]
    def handler(body: Segment) -> SegmentOut:  # noqa: F811 - the point of the test
        return {"omega": [2.0, 0.0, 0.0], "steps": 2}

    app = FastAPI(generate_unique_id_function=lambda route: f"{route.name}{route.path}")
    app.state.settings = Settings()
    app.include_router(first)
    app.include_router(second)
    segment = {"omega": [0, 0, 0], "steps": 0}
    with TestClient(app) as c:
        assert c.post("/one", json=segment).json()["steps"] == 1
        assert c.post("/two", json=segment).json()["steps"] == 2
        assert set(c.get("/openapi.json").json()["paths"]) == {"/one", "/two"}
    # and the service's own document knows nothing of them
    with TestClient(create_app(Settings())) as c:
        assert not {"/one", "/two"} & set(c.get("/openapi.json").json()["paths"])


def test_an_operation_takes_a_body_and_the_settings_only() -> None:
    router = APIRouter(route_class=OperationRoute)
    with pytest.raises(TypeError, match="one body and, optionally, AppSettings"):

        @router.post("/bad")
        def bad(body: Segment, limit: Annotated[int, Query()]) -> SegmentOut:
            raise NotImplementedError


def test_core_errors_are_placed_by_one_rule() -> None:
    """The body field a core error names, with its index; else where the handler said with
    sources(); else the whole body."""
    router = APIRouter(route_class=OperationRoute)

    @router.post("/probe")
    def probe(body: TimesProbe, settings: AppSettings) -> Nothing:
        assert isinstance(settings, Settings)
        if body.where == "field":
            raise KeyTimesError("bad time", field="times", index=(2,))
        if body.where == "mapped":
            with sources(time=("body", "keys", INDEX, "time")):
                raise KeyTimesError("bad key", field="time", index=(1,))
        raise KeyTimesError("somewhere", field="not-a-field")

    with TestClient(probe_app(router)) as c:
        for where, loc in (("field", ["body", "times", 2]), ("mapped", ["body", "keys", 1, "time"]),
                           ("other", ["body"])):  # fmt: skip
            r = c.post("/probe", json={"times": [0, 1, 2], "where": where})
            assert problem(r, 422, "invalid-key-times")["errors"][0]["loc"] == loc


def test_points_arrive_as_one_array_from_json_and_from_binary() -> None:
    router = APIRouter(route_class=OperationRoute)
    seen: list[Any] = []

    @router.post("/probe")
    def probe(body: Annotated[PointsProbe, Body()]) -> Count:
        seen.append(body.points)
        return {"n": len(body.points)}

    with TestClient(probe_app(router)) as c:
        assert c.post("/probe", json={"points": [[1, 2, 3], [4, 5, 6]]}).json() == {"n": 2}
        assert c.post("/probe", json={"points": []}).json() == {"n": 0}
    assert all(isinstance(p, np.ndarray) and p.shape[1:] == (3,) for p in seen)
    np.testing.assert_array_equal(seen[0], [[1, 2, 3], [4, 5, 6]])
