"""Project checks for schemathesis (loaded through SCHEMATHESIS_HOOKS=tests.fuzz.hooks).

The schema cannot say that a quaternion must not be zero, a matrix must be orthonormal or a
result must stay finite, nor bound a product like frames x points, so schema-valid data may get
a documented 422 or 413. The configuration therefore accepts those for positive data; these
checks keep that from hiding real bugs.
"""

from __future__ import annotations

from typing import Any

import schemathesis


def _json(response: Any) -> Any:
    try:
        return response.json()
    except ValueError:
        return None


@schemathesis.check
def positive_data_fails_only_on_semantic_rules(ctx: Any, response: Any, case: Any) -> None:
    """A schema-valid request may only be refused for a rule or limit the schema cannot state."""
    meta = case.meta
    if meta is None or not meta.generation.mode.is_positive:
        return
    body = _json(response)
    kind = body.get("type") if isinstance(body, dict) else None
    if response.status_code == 413 and kind != "/problems/limit-exceeded":
        raise AssertionError(f"schema-valid data refused with {kind}: {response.text[:500]}")
    # a domain problem (zero-norm, not-orthogonal, invalid-inertia, non-finite-result, ...) is
    # any 422 type except the schema's own
    if response.status_code == 422 and kind in (None, "/problems/validation-error"):
        raise AssertionError(f"schema-valid data rejected with {kind}: {response.text[:500]}")


@schemathesis.check
def no_null_numbers(ctx: Any, response: Any, case: Any) -> None:
    """Successful answers never contain null (a null would be a NaN that slipped out)."""
    if 200 <= response.status_code < 300 and b"null" in response.content:
        raise AssertionError("null in a successful response")


@schemathesis.check
class every_operation_succeeds_sometimes:  # noqa: N801 - schemathesis names checks by class
    """Each tested operation answered 2xx at least once, so the run explored real behaviour."""

    def __init__(self) -> None:
        self.tested: set[str] = set()
        self.reached: set[str] = set()

    def after_response(self, ctx: Any, response: Any, case: Any) -> None:
        self.tested.add(case.operation.label)
        if 200 <= response.status_code < 300:
            self.reached.add(case.operation.label)

    def after_run(self, ctx: Any) -> None:
        never = self.tested - self.reached
        if never:
            raise AssertionError("never answered 2xx: " + ", ".join(sorted(never)))
