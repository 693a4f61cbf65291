"""Stopping without resetting requests: uvicorn's supervisor and HTTP protocol, two changes each.

On SIGTERM uvicorn stops accepting, answers the requests in flight and closes every other
connection. With 2 workers and 6 clients looping, 8 requests a stop were reset (measured by
tests/test_attacks.py), for three reasons, fixed here:

- The supervisor holds a copy of the listening socket, and accepts nothing. Kept until it exits,
  that copy keeps the socket listening after the workers have closed theirs: the kernel completes
  new connections into the backlog, and resets them all when the supervisor exits.
  :class:`Supervisor` closes its copy before it signals the workers, so the socket stops
  listening when the last worker closes its copy: a new connection is then refused (which a
  client or proxy may retry anywhere: nothing was sent), not accepted and then reset.
- Closing the listening socket resets the connections the kernel has queued on it but no worker
  has accepted yet (a few at every stop, with clients looping). :class:`DrainingServer` accepts
  them all and closes the socket right after the accept that found none, and serves them like
  the rest. A connection the kernel completes in the microseconds between that accept and the
  close is still reset, as Linux has no way to stop listening that keeps the queue (none in 100
  stops with 6 clients looping; a proxy that stops sending first sees none).
- A worker closes connections without a request in progress at once; a request that had just
  arrived on one, not yet read from the socket, was reset with it. :class:`DrainingProtocol`
  gives such connections :data:`GRACE` seconds: a request that arrives then is answered, with
  ``Connection: close``; a connection still idle after it is closed.
"""

from __future__ import annotations

import asyncio
import os
import socket
import time
from typing import Any

from uvicorn import Server
from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol
from uvicorn.supervisors import Multiprocess, multiprocess

#: Seconds an idle connection may still bring a request after SIGTERM.
GRACE = 1.0


class DrainingProtocol(HttpToolsProtocol):
    """uvicorn's httptools protocol, which answers what arrives in the shutdown grace period."""

    def shutdown(self) -> None:
        self.deadline = time.monotonic()  # every request from now on: Connection: close
        if self.cycle is None or self.cycle.response_complete:
            self.loop.call_later(GRACE, self._close_if_idle)
        else:
            self.cycle.keep_alive = False

    def _close_if_idle(self) -> None:
        # a request that arrived in the grace period closes the connection once answered
        if (self.cycle is None or self.cycle.response_complete) and not self.transport.is_closing():
            self.transport.close()


class DrainingServer(Server):
    """uvicorn's server, which accepts what the kernel has queued before it stops listening."""

    async def shutdown(self, sockets: list[socket.socket] | None = None) -> None:
        listeners = [
            socket.socket(fileno=os.dup(s.fileno())) for server in self.servers
            for s in server.sockets
        ]  # fmt: skip
        for server in self.servers:  # the copies above keep the socket listening
            server.close()
        queued: list[socket.socket] = []
        for listener in listeners:
            listener.setblocking(False)
            while True:
                try:
                    queued.append(listener.accept()[0])
                except OSError:  # BlockingIOError: nothing more queued
                    # at once: a connection the kernel queues from now until the socket's last
                    # copy closes is reset, and nothing can shut that window (closing or
                    # shutting down a listening socket resets its queue); here it lasts
                    # microseconds, not the time it takes to close asyncio's servers.
                    listener.close()
                    break
        loop = asyncio.get_running_loop()
        for conn in queued:
            await loop.connect_accepted_socket(self._protocol, conn)
        await super().shutdown(sockets)

    def _protocol(self) -> asyncio.Protocol:
        protocol: asyncio.Protocol = self.config.http_protocol_class(  # type: ignore[call-arg]
            config=self.config, server_state=self.server_state, app_state=self.lifespan.state
        )
        return protocol


class Worker(multiprocess.Process):
    """A worker process of :class:`Supervisor`: it serves with :class:`DrainingServer`."""

    @property
    def server(self) -> Server:
        if self._server is None:
            self._server = DrainingServer(config=self.config)
        return self._server


class Supervisor(Multiprocess):
    """uvicorn's multi-worker supervisor, which lets go of the listening socket first and whose
    workers are :class:`Worker` processes."""

    def run(self) -> None:
        # uvicorn's supervisor makes its workers with its module's `Process`, at start-up and
        # to replace one that died, and takes no parameter for it: ours while it runs (only the
        # supervisor process runs this; its workers make no processes).
        original: Any = multiprocess.Process
        multiprocess.Process = Worker  # type: ignore[misc]
        try:
            super().run()
        finally:
            multiprocess.Process = original  # type: ignore[misc]

    def terminate_all(self) -> None:
        for sock in self.sockets:
            sock.close()
        super().terminate_all()
