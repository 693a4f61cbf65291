"""The OpenAPI document: every operation is summarised, states its conventions, and carries
request examples that really work and answer in the documented shape."""

from __future__ import annotations

from typing import Any

import jsonschema_rs
import pytest
from fastapi.routing import APIRoute, iter_route_contexts
from fastapi.testclient import TestClient
from pydantic import TypeAdapter

from service.config import Settings
from service.main import create_app


@pytest.fixture(scope="module")
def spec(client: TestClient) -> dict[str, Any]:
    r = client.get("/openapi.json")
    assert r.status_code == 200
    out: dict[str, Any] = r.json()
    return out


def schema_validator(spec: dict[str, Any], schema: dict[str, Any]) -> Any:
    """A JSON Schema validator for ``schema`` whose $refs point into the OpenAPI components."""
    return jsonschema_rs.validator_for({**schema, "components": spec["components"]})


def operations(spec: dict[str, Any]) -> list[tuple[str, str, dict[str, Any]]]:
    return [
        (path, method, op) for path, item in spec["paths"].items() for method, op in item.items()
    ]


def test_every_operation_has_summary_and_description(spec: dict[str, Any]) -> None:
    ops = operations(spec)
    assert {p for p, _, _ in ops} >= {"/v1/convert", "/v1/rotate", "/v1/compose", "/v1/relative",
                                      "/healthz"}  # fmt: skip
    for path, _, op in ops:
        assert op.get("summary"), path
        assert op.get("description"), path
        if path.startswith("/v1/"):
            assert "Conventions" in op["description"], path
            assert "`output_axes`" in op["description"], path


def test_every_json_operation_has_working_examples(
    client: TestClient, spec: dict[str, Any]
) -> None:
    routes = {
        c.original_route.name: c.original_route
        for c in iter_route_contexts(client.app.routes)  # type: ignore[attr-defined]
        if isinstance(c.original_route, APIRoute)
    }
    seen = 0
    for path, method, op in operations(spec):
        if method != "post":
            continue
        content = op["requestBody"]["content"]["application/json"]
        assert content["schema"], path
        assert content["examples"], path
        model: Any = routes[op["operationId"]].response_model
        response: TypeAdapter[Any] = TypeAdapter(model)
        request_schema = schema_validator(spec, content["schema"])
        response_schema = schema_validator(
            spec, op["responses"]["200"]["content"]["application/json"]["schema"]
        )
        for name, example in content["examples"].items():
            assert example["summary"], (path, name)
            request_schema.validate(example["value"])
            r = client.post(path, json=example["value"])
            assert r.status_code == 200, (path, name, r.text)
            response.validate_python(r.json())
            response_schema.validate(r.json())
            assert "null" not in r.text
            seen += 1
    assert seen >= 6


def test_errors_are_documented_as_problems(spec: dict[str, Any]) -> None:
    assert "Problem" in spec["components"]["schemas"]
    assert "HTTPValidationError" not in spec["components"]["schemas"]
    for path, method, op in operations(spec):
        if method == "post":
            for status in ("400", "413", "415", "422"):
                content = op["responses"][status]["content"]
                assert list(content) == ["application/problem+json"], (path, status)


def test_refs_resolve(spec: dict[str, Any]) -> None:
    names = set(spec["components"]["schemas"])

    def walk(node: Any) -> None:
        if isinstance(node, dict):
            ref = node.get("$ref")
            if ref is not None:
                assert ref.startswith("#/components/schemas/") and ref.rsplit("/", 1)[1] in names, (
                    ref
                )
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(spec)


def test_no_schema_is_nullable(spec: dict[str, Any]) -> None:
    """Responses never contain null, and requests never accept it: no schema may say null."""
    text = str(spec["components"]["schemas"])
    assert "'null'" not in text and "None" not in text


def test_docs_can_be_switched_off() -> None:
    with TestClient(create_app(Settings(docs_enabled=False))) as c:
        assert c.get("/openapi.json").status_code == 404
        assert c.get("/docs").status_code == 404
        assert c.get("/healthz").status_code == 200


def test_healthz(client: TestClient) -> None:
    r = client.get("/healthz")
    assert r.status_code == 200
    assert r.json() == {"status": "ok"}


def test_error_bodies_match_the_problem_schema(client: TestClient, spec: dict[str, Any]) -> None:
    validator = schema_validator(spec, {"$ref": "#/components/schemas/Problem"})
    for r in (
        client.post("/v1/convert", content=b"{", headers={"content-type": "application/json"}),
        client.post(
            "/v1/convert", json={"rotation": {"type": "quaternion", "w": 0, "x": 0, "y": 0, "z": 0}}
        ),
        client.get("/v1/convert"),
        client.get("/nowhere"),
    ):
        validator.validate(r.json())
