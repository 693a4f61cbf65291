"""The one exception of the client's own: a problem answer from the service."""

from __future__ import annotations

import json
from typing import Any

import httpx

PROBLEM_MEDIA_TYPE = "application/problem+json"


class ProblemError(Exception):
    """The service answered with an error status (4xx or 5xx).

    The attributes are the RFC 9457 problem details exactly as the service sent them:
    ``status`` (int), ``type`` (e.g. ``"/problems/zero-norm"``), ``title``, ``detail``,
    ``instance`` (the request path) and ``errors``, a list of ``{"loc", "msg", "type"}`` whose
    ``loc`` is the JSON path of the offending value (``["body", "rotation", "w"]``). ``body``
    holds the whole problem object and ``response`` the :class:`httpx.Response`.

    An error answer that is not problem+json (e.g. a proxy's HTML 502, or uvicorn's plain-text
    503 when its concurrency limit is hit) is reported the way RFC 9457 reads such answers:
    ``type`` ``"about:blank"``, ``title`` the HTTP reason phrase, ``detail`` the start of the
    body text, ``errors`` empty.
    """

    def __init__(
        self,
        status: int,
        type: str,
        title: str,
        detail: str,
        errors: list[dict[str, Any]] | None = None,
        *,
        instance: str | None = None,
        body: dict[str, Any] | None = None,
        response: httpx.Response | None = None,
    ) -> None:
        super().__init__(f"{status} {title}: {detail}")
        self.status = status
        self.type = type
        self.title = title
        self.detail = detail
        self.errors: list[dict[str, Any]] = list(errors or [])
        self.instance = instance
        self.body: dict[str, Any] = body if body is not None else {}
        self.response = response

    @classmethod
    def from_response(cls, response: httpx.Response) -> ProblemError:
        """The problem an error ``response`` carries (see the class doc for non-problem ones)."""
        body = _problem_body(response)
        if body is None:
            text = response.text.strip()
            return cls(
                response.status_code,
                "about:blank",
                response.reason_phrase or f"HTTP {response.status_code}",
                text[:500] or response.reason_phrase,
                response=response,
            )
        errors = body.get("errors")
        return cls(
            int(body.get("status", response.status_code)),
            str(body.get("type", "about:blank")),
            str(body.get("title", response.reason_phrase)),
            str(body.get("detail", "")),
            errors if isinstance(errors, list) else [],
            instance=body.get("instance"),
            body=body,
            response=response,
        )


def _problem_body(response: httpx.Response) -> dict[str, Any] | None:
    media = response.headers.get("content-type", "").split(";")[0].strip().lower()
    if media not in (PROBLEM_MEDIA_TYPE, "application/json"):
        return None
    try:
        body = json.loads(response.content)
    except ValueError:
        return None
    return body if isinstance(body, dict) else None
