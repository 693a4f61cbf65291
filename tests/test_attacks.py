"""Regressions for findings of an attack run that need a real server (uvicorn on loopback):
slow bodies must not take the in-flight slots of other requests, a client that never reads a
large answer must not pin it, a SIGTERM must not reset requests, and ROTATION_ACCESS_LOG=false
must not turn uvicorn's own access log on. Every loop is bounded in count and time.
(The same attacks through the reverse proxy, at full size, are in tests/edge.)"""

from __future__ import annotations

import signal
import socket
import sys
import tempfile
import threading
import time
from collections import Counter

import httpx
import orjson
import pytest

from bench.client import rss_bytes

from .servers import serve

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")

CONVERT = orjson.dumps({"rotation": {"type": "cardan", "angles": [0, 0, 0]}, "to": ["quaternion"]})
#: 10,000 frames x 100 points: a 917-byte request for a ~67 MB answer
SLERP = orjson.dumps(
    {
        "start": {"type": "cardan", "angles": [0, 0, 0]},
        "end": {"type": "cardan", "angles": [0.1, 0.2, 0.3]},
        "frames": 10_000,
        "to": ["quaternion"],
        "points": [[i * 0.01, 1.0, -0.5] for i in range(100)],
    }
)


def request(path: str, body: bytes, close: bool = False) -> bytes:
    head = (
        f"POST {path} HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\n"
        f"Content-Length: {len(body)}\r\n{'Connection: close' + chr(13) + chr(10) if close else ''}"
        "\r\n"
    )
    return head.encode() + body


def read_response(sock: socket.socket) -> bytes:
    data = b""
    while chunk := sock.recv(1 << 20):
        data += chunk
    return data


def test_slow_bodies_do_not_take_the_slots_of_other_requests() -> None:
    """256 connections that sent headers and one byte of a 100-byte body made every other /v1
    request get 503 until the body timeout: a request counts against ROTATION_MAX_IN_FLIGHT
    once its body has arrived."""
    with serve(workers="1", max_in_flight="8", body_timeout="3") as server:
        slow = []
        try:
            for _ in range(16):  # twice the limit
                s = socket.create_connection(("127.0.0.1", server.port), timeout=10)
                s.sendall(request("/v1/convert", b"{" + b" " * 99)[:-99])
                slow.append(s)
            time.sleep(0.3)  # every slow request is in the app, reading its body
            with httpx.Client(base_url=server.base, timeout=5) as client:
                answers = Counter(
                    client.post("/v1/convert", content=CONVERT,
                                headers={"content-type": "application/json"}).status_code
                    for _ in range(20)
                )  # fmt: skip
            assert answers == {200: 20}, answers
            for s in slow:  # and the slow ones still get their 408 when the body timeout ends
                assert read_response(s).startswith(b"HTTP/1.1 408"), "no 408"
        finally:
            for s in slow:
                s.close()


def test_a_client_that_never_reads_its_answer_is_cut_off_and_frees_it() -> None:
    """Each connection that asked for a ~67 MB answer and never read it pinned 65-78 MB for as
    long as it stayed open. Answers now go out in chunks, each of which the client must accept
    within ROTATION_SEND_TIMEOUT; past it the rest of the answer is dropped."""
    clients = 3
    with serve(workers="1", send_timeout="2") as server:
        baseline = rss_bytes(server.process.pid)
        hanging = []
        try:
            for _ in range(clients):
                s = socket.socket()
                s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 64 * 1024)
                s.settimeout(30)
                s.connect(("127.0.0.1", server.port))
                s.sendall(request("/v1/slerp", SLERP))
                hanging.append(s)
            # the answers are built (~1 s each), then sent until the send timeout cuts them off
            time.sleep(clients * 1.5 + 2 + 2)
            held_while_hanging = rss_bytes(server.process.pid)
            received = [len(read_response(s)) for s in hanging]  # what was sent before the cut
        finally:
            for s in hanging:
                s.close()
        time.sleep(1)
        gone = rss_bytes(server.process.pid)
        with httpx.Client(base_url=server.base, timeout=30) as client:  # and it still serves
            full = client.post("/v1/slerp", content=SLERP,
                               headers={"content-type": "application/json"})  # fmt: skip
        assert full.status_code == 200
    size = len(full.content)
    assert size > 60e6, size
    assert all(n < size / 2 for n in received), (received, size)  # cut off, not completed
    held = (held_while_hanging - gone) / 1e6
    print(f"baseline {baseline / 1e6:.0f} MB; held by {clients} non-readers {held:.0f} MB")
    assert held < 30, f"{held:.0f} MB still held by clients that were cut off"


@pytest.mark.parametrize("ours", ["true", "false"])
def test_uvicorn_access_log_stays_off_whatever_ours_is(ours: str) -> None:
    """ROTATION_ACCESS_LOG=false turned uvicorn's plain-text access log on."""
    with tempfile.TemporaryFile() as out:
        with serve(stdout=out, log_level="info", access_log=ours) as server:
            for _ in range(3):
                httpx.post(f"{server.base}/v1/convert", content=CONVERT,
                           headers={"content-type": "application/json"})  # fmt: skip
        out.seek(0)
        text = out.read().decode()
    assert "POST /v1/convert" not in text, text[-2000:]  # uvicorn's line
    assert ('"logger":"service.access"' in text) == (ours == "true"), text[-2000:]  # ours


def loop_requests(
    address: tuple[str, int], stop: threading.Event, outcomes: list[tuple[str, float]]
) -> None:
    """One new connection per request until ``stop`` (30 s at most); record each outcome and
    when the connection was made: ok, a bad answer, a reset (the request was sent and is lost),
    or no connection (refused, or another error of connect: nothing was sent, safe to retry
    anywhere), with the error's class and number, which tell the failures apart."""
    deadline = time.monotonic() + 30
    while not stop.is_set() and time.monotonic() < deadline:
        s = socket.socket()
        s.settimeout(2)
        try:
            s.connect(address)
        except OSError as exc:  # refused; or no route, timed out: a container that is gone
            kind = "refused" if isinstance(exc, ConnectionRefusedError) else "not connected"
            outcomes.append((f"{kind} ({type(exc).__name__} {exc.errno})", time.monotonic()))
            s.close()
            time.sleep(0.01)
            continue
        s.settimeout(15)
        connected = time.monotonic()
        try:
            s.sendall(request("/v1/convert", CONVERT, close=True))
            ok = read_response(s).startswith(b"HTTP/1.1 200")
            outcomes.append(("ok" if ok else "bad answer", connected))
        except OSError as exc:
            outcomes.append((f"reset ({type(exc).__name__})", connected))
        finally:
            s.close()


def lost(outcomes: Counter[str]) -> dict[str, int]:
    """The outcomes of :func:`loop_requests` that lost a request: resets and bad answers (a
    connect that failed, refused or otherwise, sent nothing: safe to retry anywhere)."""
    return {k: n for k, n in outcomes.items() if not k.startswith(("ok", "refused", "not "))}


def test_sigterm_with_two_workers_resets_no_request() -> None:
    """SIGTERM to the supervisor (as `docker stop` sends it) while 6 clients loop: every
    request that got a connection is answered; the others are refused, never reset (8 were)."""
    with serve(workers="2") as server:
        stop, outcomes = threading.Event(), list[tuple[str, float]]()
        address = ("127.0.0.1", server.port)
        threads = [
            threading.Thread(target=loop_requests, args=(address, stop, outcomes)) for _ in range(6)
        ]
        for t in threads:
            t.start()
        try:
            time.sleep(1)
            signalled = time.monotonic()
            server.process.send_signal(signal.SIGTERM)  # the supervisor only
            exit_code = server.process.wait(20)
            time.sleep(0.3)
        finally:
            stop.set()
            for t in threads:
                t.join(20)
    before = Counter(kind for kind, at in outcomes if at < signalled)
    after = Counter(kind for kind, at in outcomes if at >= signalled)
    print(f"connected before SIGTERM: {dict(before)}; after: {dict(after)}")
    assert exit_code == 0
    assert set(before) == {"ok"}, before
    # a connection can fail at connect in other ways than refused, once in many stops (CI saw
    # one): nothing was sent on it, so it loses no request
    assert not lost(after), after
    assert any(kind.startswith("refused") for kind in after)  # it did stop, clients saw it stop
