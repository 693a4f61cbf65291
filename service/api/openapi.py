"""The OpenAPI document: FastAPI's, plus what FastAPI cannot say.

FastAPI generates every path from the routes: request bodies from the handlers' typed bodies
(with their ``Body(openapi_examples=...)``), answers from the ``TypedDict`` they return, problem
answers from ``responses=PROBLEMS``. This module adds what no route declares:

- the ``Problem`` schema (problem answers use ``application/problem+json``, a media type
  FastAPI's ``responses={... "model": ...}`` cannot name);
- the answers the middleware gives on every route (408, 413, 503, 401 with API keys) and the
  ``ApiKey`` security scheme;
- for operations that take binary arrays, the ``request`` query parameter (a JSON object,
  which FastAPI's query parameters cannot be) and the binary media types;
- for operations that also answer with a picture, its media type and the 406 problem.
"""

from __future__ import annotations

import copy
from typing import Any

from fastapi import FastAPI
from fastapi.routing import iter_route_contexts

from .errors import PROBLEM_MEDIA_TYPE, PROBLEM_TYPES
from .middleware import OPEN_PATHS, UNLIMITED_PATHS
from .routing import OperationRoute, binary_openapi
from .schemas.common import Problem

REF_TEMPLATE = "#/components/schemas/{model}"

ERROR_DESCRIPTIONS = {
    400: "Malformed JSON or an empty body.",
    401: "API key missing or not valid (only when the server is configured with keys).",
    404: "Not found.",
    408: "The request body did not arrive within the server's body timeout.",
    413: "A limit was exceeded (body size, rotations, points, frames or steps).",
    406: "The Accept header asks for a picture (image/svg+xml) of a request without points.",
    415: "The body is not application/json.",
    422: "Invalid input: schema violation, non-finite number, or a domain error (zero "
    "quaternion or axis, non-orthonormal or improper matrix, ...). `type` names which.",
    503: "Too many requests in flight on this worker; retry after `Retry-After` seconds.",
}


def problem_response(status: int) -> dict[str, Any]:
    return {
        "description": ERROR_DESCRIPTIONS.get(status, PROBLEM_TYPES["http-error"][1]),
        "content": {PROBLEM_MEDIA_TYPE: {"schema": {"$ref": REF_TEMPLATE.format(model="Problem")}}},
    }


#: ``responses=`` of every operation that reads a JSON body
PROBLEMS: dict[int | str, dict[str, Any]] = {
    status: problem_response(status) for status in (400, 413, 415, 422)
}


def complete(schema: dict[str, Any], app: FastAPI) -> None:
    """Add to FastAPI's ``schema`` what it cannot generate (see the module doc)."""
    components = schema.setdefault("components", {}).setdefault("schemas", {})
    problem = Problem.model_json_schema(ref_template=REF_TEMPLATE)
    components.update(problem.pop("$defs", {}))
    components["Problem"] = problem

    for context in iter_route_contexts(app.routes):
        route = context.original_route
        if isinstance(route, OperationRoute) and route.serving.binary is not None:
            operation = schema["paths"][context.path_format]["post"]
            name = route.fields_model.__name__
            fields = copy.deepcopy(components[name.removesuffix("Fields")])
            field = route.serving.binary.field
            fields["properties"].pop(field, None)
            required = fields.get("required", [])
            if field in required:
                required.remove(field)
            # The binary body is one of two alternatives (convert's `rotations`): the other one
            # (`rotation`) cannot be in the request fields then.
            alternatives = fields.get("oneOf", [])
            if {"required": [field]} in alternatives:
                del fields["oneOf"]
                for branch in alternatives:
                    for other in branch["required"]:
                        fields["properties"].pop(other, None)
            fields["title"] = f"{fields.get('title', name)} without {route.serving.binary.field}"
            components[name] = fields
            binary_openapi(operation, REF_TEMPLATE.format(model=name))
        if isinstance(route, OperationRoute) and route.serving.renderings:
            rendering_openapi(schema["paths"][context.path_format]["post"], route)

    settings = app.state.settings
    for path, item in schema["paths"].items():
        for method, op in item.items():
            responses = op.setdefault("responses", {})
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


def rendering_openapi(operation: dict[str, Any], route: OperationRoute) -> None:
    """The answer's other media types (pictures), and the 406 for a request that has nothing
    to draw."""
    success = operation["responses"]["200"]
    for rendering in route.serving.renderings:
        success["content"][rendering.media_type] = {"schema": {"type": "string"}}
    success.setdefault("headers", {})["X-Conventions"] = {
        "description": "With an answer other than JSON: the conventions, as JSON.",
        "schema": {"type": "string"},
    }
    operation["responses"]["406"] = problem_response(406)


def install(app: FastAPI) -> None:
    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            complete(FastAPI.openapi(app), app)
        return app.openapi_schema  # type: ignore[return-value]

    app.openapi = openapi  # type: ignore[method-assign]
