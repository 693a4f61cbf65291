"""The OpenAPI document: FastAPI's, completed with the bodies that :mod:`operations` validates.

JSON operations read their bodies themselves (see :mod:`service.api.operations`), so FastAPI does
not see their models. Here every request model (validation mode), response model (serialization
mode) and the problem model are rendered in one pass, so that shared models get one consistent
name, and each operation gets its request body with examples, its 200 schema and its problem
responses.
"""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi
from pydantic import TypeAdapter
from pydantic.json_schema import GenerateJsonSchema, JsonSchemaValue
from pydantic_core import core_schema

from .errors import PROBLEM_MEDIA_TYPE, PROBLEM_TYPES
from .middleware import OPEN_PATHS, UNLIMITED_PATHS
from .operations import DOCS
from .schemas.common import Problem

REF_TEMPLATE = "#/components/schemas/{model}"

ERROR_DESCRIPTIONS = {
    400: "Malformed JSON or an empty body.",
    401: "API key missing or not valid (only when the server is configured with keys).",
    404: "Not found.",
    408: "The request body did not arrive within the server's body timeout.",
    413: "A limit was exceeded (body size, rotations, points, frames or steps).",
    415: "The body is not application/json.",
    422: "Invalid input: schema violation, non-finite number, or a domain error (zero "
    "quaternion or axis, non-orthonormal or improper matrix, ...). `type` names which.",
    503: "Too many requests in flight on this worker; retry after `Retry-After` seconds.",
}


class NoNullSchema(GenerateJsonSchema):
    """Responses never contain ``null`` (absent fields are left out), so optional output fields
    are documented as their type alone, not ``anyOf [type, null]``."""

    def nullable_schema(self, schema: core_schema.NullableSchema) -> JsonSchemaValue:
        return self.generate_inner(schema["schema"])

    def default_schema(self, schema: core_schema.WithDefaultSchema) -> JsonSchemaValue:
        result = super().default_schema(schema)
        if result.get("default", ...) is None:
            del result["default"]
        return result


def problem_response(status: int) -> dict[str, Any]:
    return {
        "description": ERROR_DESCRIPTIONS.get(status, PROBLEM_TYPES["http-error"][1]),
        "content": {PROBLEM_MEDIA_TYPE: {"schema": {"$ref": REF_TEMPLATE.format(model="Problem")}}},
    }


def build(app: FastAPI) -> dict[str, Any]:
    schema = get_openapi(
        title=app.title,
        version=app.version,
        description=app.description,
        routes=app.routes,
        tags=app.openapi_tags,
    )
    operations = [
        (op, DOCS[op["operationId"]])
        for path in schema["paths"].values()
        for op in path.values()
        if op.get("operationId") in DOCS
    ]
    inputs: list[tuple[tuple[str, int], Any, TypeAdapter[Any]]] = [
        (("problem", 0), "serialization", TypeAdapter(Problem))
    ]
    for n, (_, doc) in enumerate(operations):
        inputs.append((("request", n), "validation", TypeAdapter(doc.request)))
        inputs.append((("response", n), "serialization", TypeAdapter(doc.response)))
    refs, defs = TypeAdapter.json_schemas(
        inputs, ref_template=REF_TEMPLATE, schema_generator=NoNullSchema
    )
    components = schema.setdefault("components", {}).setdefault("schemas", {})
    components.update(defs.get("$defs", {}))
    components.pop("HTTPValidationError", None)
    components.pop("ValidationError", None)

    for n, (op, doc) in enumerate(operations):
        op["requestBody"] = {
            "required": True,
            "content": {
                "application/json": {
                    "schema": refs[(("request", n), "validation")],
                    "examples": doc.examples,
                }
            },
        }
        responses = {
            "200": {
                "description": "Success.",
                "content": {
                    "application/json": {"schema": refs[(("response", n), "serialization")]}
                },
            }
        }
        responses.update({str(status): problem_response(status) for status in doc.errors})
        op["responses"] = responses

    settings = app.state.settings
    for path, item in schema["paths"].items():
        for method, op in item.items():
            responses = op.setdefault("responses", {})
            # FastAPI documents its own 422 body for routes with parameters; ours is a problem.
            if "422" in responses:
                responses["422"] = problem_response(422)
            if method == "post":
                responses["408"] = problem_response(408)
                responses["413"] = problem_response(413)
            if path not in UNLIMITED_PATHS:
                responses["503"] = problem_response(503)
            if settings.api_keys and path not in OPEN_PATHS:
                responses["401"] = problem_response(401)
                op["security"] = [{"ApiKey": []}]
    if settings.api_keys:
        schema["components"]["securitySchemes"] = {
            "ApiKey": {"type": "apiKey", "in": "header", "name": "X-API-Key"}
        }
    return schema


def install(app: FastAPI) -> None:
    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            app.openapi_schema = build(app)
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
