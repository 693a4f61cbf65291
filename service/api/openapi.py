"""The OpenAPI document: FastAPI's, completed with the bodies that :mod:`operations` validates.

JSON operations read their bodies themselves (see :mod:`service.api.operations`), so FastAPI does
not see their models. Here every request model (validation mode), response model (serialization
mode) and the problem model are rendered in one pass, so that shared models get one consistent
name, and each operation gets its request body with examples, its 200 schema and its problem
responses.
"""

from __future__ import annotations

import copy
from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi
from pydantic import TypeAdapter
from pydantic.json_schema import GenerateJsonSchema, JsonSchemaValue
from pydantic_core import core_schema

from .arrays import BINARY_TYPES
from .errors import PROBLEM_MEDIA_TYPE, PROBLEM_TYPES
from .middleware import OPEN_PATHS, UNLIMITED_PATHS
from .operations import DOCS, Binary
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


BINARY_DOC = """

**Binary points.** Instead of JSON, the points may be the body as a NumPy `.npy` array
(`Content-Type: application/x-npy`, float64, shape (n, 3)) or as raw little-endian float64
(`application/octet-stream`, x y z per point), with the other fields as a JSON object in the
`request` query parameter. `Accept: application/x-npy` (or `application/octet-stream`) answers
with the result points in that format ({result}), and the conventions in the `X-Conventions`
header. For example, with `points.npy` written by `numpy.save`:

    {example}
"""
BINARY_BODY = {"schema": {"type": "string", "format": "binary"}}


def document_binary(
    op: dict[str, Any], binary: Binary, request_ref: dict[str, Any], components: dict[str, Any]
) -> None:
    """Add the binary media types, the ``request`` query parameter and their description."""
    name = request_ref["$ref"].rsplit("/", 1)[1]
    fields = copy.deepcopy(components[name])
    fields["properties"].pop("points", None)
    if "points" in fields.get("required", []):
        fields["required"].remove("points")
    fields["title"] = f"{fields.get('title', name)} without points"
    components[f"{name}Fields"] = fields
    op.setdefault("parameters", []).append(
        {
            "name": "request",
            "in": "query",
            "required": False,
            "description": "With a binary body (required then): the request's other fields, "
            "as a JSON object. With a JSON body it is not needed, and checked if sent.",
            "content": {
                "application/json": {"schema": {"$ref": REF_TEMPLATE.format(model=f"{name}Fields")}}
            },
        }
    )
    op["requestBody"]["content"].update(dict.fromkeys(BINARY_TYPES, BINARY_BODY))
    op["requestBody"]["description"] = "JSON, or the points as a binary array (see above)."
    success = op["responses"]["200"]
    success["content"].update(dict.fromkeys(BINARY_TYPES, BINARY_BODY))
    success["headers"] = {
        "X-Conventions": {
            "description": "With a binary answer: the conventions, as JSON.",
            "schema": {"type": "string"},
        }
    }
    op["description"] += BINARY_DOC.format(result=binary.shape, example=binary.example)


def build(app: FastAPI) -> dict[str, Any]:
    schema = get_openapi(
        title=app.title,
        version=app.version,
        description=app.description,
        routes=app.routes,
        tags=app.openapi_tags,
    )
    routed = {getattr(route, "name", None) for route in app.routes}
    operations = []
    for name, doc in DOCS.items():
        if name not in routed:
            continue
        op: dict[str, Any] = {"tags": doc.tags, "summary": doc.summary,
              "description": doc.description,
              "operationId": name}  # fmt: skip
        schema["paths"].setdefault(doc.path, {})["post"] = op
        operations.append((op, doc))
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
        if doc.binary:
            document_binary(op, doc.binary, refs[(("request", n), "validation")], components)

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
