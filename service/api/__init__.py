"""The HTTP layer: schemas, error mapping, routes. All maths is delegated to service.core."""
