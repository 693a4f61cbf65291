"""Every kind of error answer the client can meet raises ProblemError with the problem's fields,
sync and async; failures to talk to the service are httpx's exceptions, retried only where the
client documents it (broken connections, never answers or timeouts)."""

from __future__ import annotations

import re
import socket
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import httpx
import numpy as np
import pytest
from rotation_client import Client, ProblemError, cardan, quaternion

from ..servers import Server, serve
from .conftest import API_KEY
from .support import attempt

CALLS: dict[str, tuple[str, Callable[[Any], Any], int, str]] = {
    # name: (server, call, status, problem type)
    "malformed JSON": ("server", lambda c: c.call("convert", b'{"rotation": '), 400,
                       "/problems/malformed-json"),
    "no API key": ("strict", lambda c: c.convert(rotation=cardan(0, 0, 0)), 401,
                   "/problems/unauthorized"),
    "unknown path": ("server", lambda c: c.call("nowhere", {}), 404, "/problems/not-found"),
    "wrong method": ("server", lambda c: c.call("convert", method="GET"), 405,
                     "/problems/method-not-allowed"),
    "too many points (JSON)": ("keyed", lambda c: c.rotate(rotation=cardan(0, 0, 1),
                                                           points=np.ones((60, 3))), 413,
                               "/problems/limit-exceeded"),
    "too many points (.npy)": ("keyed", lambda c: c.rotate(rotation=cardan(0, 0, 1),
                                                           points=np.ones((100, 3))), 413,
                               "/problems/limit-exceeded"),
    "body too large": ("keyed", lambda c: c.rotate(rotation=cardan(0, 0, 1),
                                                   points=np.ones((1000, 3))), 413,
                       "/problems/body-too-large"),
    "schema": ("server", lambda c: c.convert(rotation={"type": "cardan", "angles": [1, 2]}), 422,
               "/problems/validation-error"),
    "domain": ("server", lambda c: c.convert(rotation=quaternion(0, 0, 0, 0)), 422,
               "/problems/zero-norm"),
    "non-finite (.npy)": ("server", lambda c: c.apply(
        transform={"type": "srt", "rotation": cardan(0, 0, 1)},
        points=np.where(np.arange(300)[:, None] == 7, np.inf, np.ones((300, 3)))), 422,
        "/problems/non-finite"),
}  # fmt: skip


def client_options(name: str) -> dict[str, Any]:
    return {"api_key": API_KEY} if name == "keyed" else {}


@pytest.mark.parametrize("mode", ["sync", "async"])
@pytest.mark.parametrize("case", list(CALLS))
def test_problem_answers_raise_problem_error(
    server: Server, strict_server: Server, mode: str, case: str
) -> None:
    which, call, status, type_ = CALLS[case]
    base = server.base if which == "server" else strict_server.base
    options = client_options(which)
    with pytest.raises(ProblemError) as caught:
        attempt(mode, call, base, **options)
    error = caught.value
    assert (error.status, error.type) == (status, type_)
    body = error.body
    assert error.title == body["title"] and error.detail == body["detail"]
    assert error.errors == body["errors"] and error.instance == body["instance"]
    assert error.response is not None and error.response.status_code == status
    assert str(error) == f"{status} {body['title']}: {body['detail']}"
    if status == 422:
        assert error.errors and error.errors[0]["loc"][0] == "body"


def test_wrong_api_key_and_the_right_one(strict_server: Server) -> None:
    with Client(strict_server.base, api_key="wrong") as client, pytest.raises(ProblemError) as e:
        client.convert(rotation=cardan(0, 0, 0))
    assert e.value.status == 401
    with Client(strict_server.base, api_key=API_KEY) as client:
        assert "rotation" in client.convert(rotation=cardan(0, 0, 0))


def in_flight(server: Server) -> float:
    """The server's requests in flight, this /metrics request included."""
    text = httpx.get(f"{server.base}/metrics", headers={"X-API-Key": API_KEY}).text
    found = re.search(r"^rotation_requests_in_flight (\S+)$", text, re.M)
    assert found, text
    return float(found[1])


def wait_for(condition: Callable[[], bool]) -> None:
    for _ in range(250):
        if condition():
            return
        threading.Event().wait(0.02)
    raise AssertionError("the server did not get there in 5 s")


@contextmanager
def held_request(server: Server) -> Iterator[None]:
    """One request in flight on ``server`` until exit, and gone from the count after (/metrics
    is outside the limit): a complete request for a ~30 MB answer whose reader never reads, so
    the server waits to send it. (A request whose body never finishes arriving would not do:
    the server counts a request against its limit only once its body is in.)"""
    body = (
        '{"start": {"type": "cardan", "angles": [0, 0, 0]}, "end": {"type": "cardan", '
        '"angles": [0, 0, 1]}, "frames": 10000, "points": ' + str([[1, 2, 3]] * 50) + "}"
    )
    with socket.create_connection(("127.0.0.1", server.port)) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        head = "POST /v1/slerp HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
        head += f"X-API-Key: {API_KEY}\r\nContent-Length: {len(body)}\r\n\r\n"
        s.sendall(head.encode() + body.encode())
        wait_for(lambda: in_flight(server) >= 2)
        yield
    wait_for(lambda: in_flight(server) == 1)


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_overloaded_is_a_problem_not_retried(strict_server: Server, mode: str) -> None:
    """503 overloaded (one request in flight allowed) is raised at once, with Retry-After."""
    convert = lambda c: c.convert(rotation=cardan(0, 0, 0))  # noqa: E731
    with held_request(strict_server), pytest.raises(ProblemError) as caught:
        attempt(mode, convert, strict_server.base, api_key=API_KEY)
    assert (caught.value.status, caught.value.type) == (503, "/problems/overloaded")
    assert caught.value.response is not None
    assert caught.value.response.headers["retry-after"] == "1"


def test_an_error_answer_that_is_not_a_problem() -> None:
    """uvicorn's own plain-text 503 (its concurrency limit): type about:blank, the reason
    phrase as title, the text as detail (RFC 9457's reading of such answers)."""
    with (
        serve(workers="1", limit_concurrency="2") as server,
        httpx.Client(base_url=server.base) as other,  # a second connection, kept alive
        Client(server.base) as client,
    ):
        assert other.get("/healthz").status_code == 200
        with pytest.raises(ProblemError) as caught:
            client.health()
    error = caught.value
    assert (error.status, error.type, error.title) == (503, "about:blank", "Service Unavailable")
    assert error.detail == "Service Unavailable" and error.errors == []


# --- transport errors and retries ---------------------------------------------------------


@contextmanager
def tcp_server(
    handle: Callable[[socket.socket, threading.Event], None],
) -> Iterator[tuple[str, list[int]]]:
    """A loopback socket server (not the service: a network that misbehaves) calling
    ``handle(connection, stopping)`` on each connection; yields its URL and the list of
    connections it accepted."""
    listener = socket.create_server(("127.0.0.1", 0))
    accepted: list[int] = []
    stop = threading.Event()

    def serve_forever() -> None:
        listener.settimeout(0.05)
        while not stop.is_set():
            try:
                conn, _ = listener.accept()
            except TimeoutError:
                continue
            accepted.append(1)
            with conn:
                handle(conn, stop)

    thread = threading.Thread(target=serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{listener.getsockname()[1]}", accepted
    finally:
        stop.set()
        thread.join(5)
        listener.close()


def hang_up(conn: socket.socket, stopping: threading.Event) -> None:
    conn.recv(65536)  # the request arrives; the connection closes without an answer


def say_nothing(conn: socket.socket, stopping: threading.Event) -> None:
    conn.recv(65536)
    stopping.wait(30)  # no answer until the test is over


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_broken_connections_are_retried_then_raised(mode: str) -> None:
    convert = lambda c: c.convert(rotation=cardan(0, 0, 0))  # noqa: E731
    # a peer that closes mid-request shows as an early EOF or, if the request was still being
    # written, as a reset: both are broken connections, and retried
    broken = (httpx.RemoteProtocolError, httpx.ReadError, httpx.WriteError)
    with tcp_server(hang_up) as (url, accepted), pytest.raises(broken):
        attempt(mode, convert, url, retries=2)
    assert len(accepted) == 3  # the first attempt and two retries


def test_no_retries_when_told() -> None:
    with tcp_server(hang_up) as (url, accepted), pytest.raises(httpx.RemoteProtocolError):
        attempt("sync", lambda c: c.health(), url, retries=0)
    assert len(accepted) == 1


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_timeouts_are_raised_not_retried(mode: str) -> None:
    with tcp_server(say_nothing) as (url, accepted), pytest.raises(httpx.ReadTimeout):
        attempt(mode, lambda c: c.health(), url, timeout=0.2)
    assert len(accepted) == 1


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_connection_refused_is_httpx_connect_error(mode: str) -> None:
    with socket.socket() as s:  # a port that nothing listens on
        s.bind(("127.0.0.1", 0))
        url = f"http://127.0.0.1:{s.getsockname()[1]}"
        with pytest.raises(httpx.ConnectError):
            attempt(mode, lambda c: c.health(), url, retries=1)


def _count(metrics: str, route: str, status: str) -> float:
    labels = f'method="POST",route="{route}",status="{status}"'
    found = re.search(rf"^rotation_requests_total\{{{labels}\}} (\S+)$", metrics, re.M)
    return float(found[1]) if found else 0.0


def test_problem_answers_are_sent_once(server: Server) -> None:
    """The service counts the requests it answers: a 422 was asked exactly once."""
    before = _count(httpx.get(f"{server.base}/metrics").text, "/v1/convert", "422")
    with Client(server.base, retries=5) as client, pytest.raises(ProblemError):
        client.convert(rotation=quaternion(0, 0, 0, 0))
    after = _count(httpx.get(f"{server.base}/metrics").text, "/v1/convert", "422")
    assert after == before + 1
