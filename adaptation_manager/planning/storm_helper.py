"""Storm in a helper process forked as a cold command starts (background.Helper).

Importing stormpy takes ~70 ms, a quarter of a cold `coadapt plan`, and the planner needs it
only at its first check. Forked before the command imports anything else, the helper imports
Storm on the second core while the command imports the rest; then it runs the work handed to
it through a pipe (the reconfiguration planning while the command reads the map, the sparse
checks), in order. Long-running planners (the planner node) gain nothing from it.

The helper ignores Ctrl-C (the command's to handle), writes to no terminal, and exits when
its request pipe closes (the command exited) or, on Linux, when the command dies.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import struct
from collections.abc import Callable
from typing import Any

from adaptation_manager.planning.background import HelperLost

_LENGTH = struct.Struct("!Q")


class StormHelper:
    """The command's end of the helper: one request at a time, answered in order."""

    def __init__(self, pid: int, requests: int, replies: int) -> None:
        self.pid = pid
        self._requests = requests
        self._replies = replies
        self._owner = os.getpid()  # a process forked from the command must not share the pipes
        self._sent = self._received = 0
        self._replies_kept: dict[int, tuple[bool, Any]] = {}

    @classmethod
    def start(cls, preload: tuple[str, ...] = ()) -> StormHelper | None:
        """Fork the helper, which imports Storm and then the `preload` modules (those of the
        work to come, so that they load while the command is still busy too). None where fork
        is unavailable or fails: the work then runs in the command's process."""
        if not hasattr(os, "fork"):
            return None
        try:
            request_read, request_write = os.pipe()
            reply_read, reply_write = os.pipe()
            pid = os.fork()
        except OSError:
            return None
        if pid == 0:  # the helper: never returns into the command's code
            status = 1
            try:
                os.close(request_write)
                os.close(reply_read)
                status = _serve(request_read, reply_write, preload)
            finally:
                os._exit(status)
        os.close(request_read)
        os.close(reply_write)
        os.set_inheritable(request_write, False)
        os.set_inheritable(reply_read, False)
        return cls(pid, request_write, reply_read)

    def submit(self, function: Callable[..., Any], args: tuple[Any, ...]) -> int:
        """Send `function(*args)` (a module-level function, picklable arguments); its ticket."""
        if os.getpid() != self._owner:
            raise HelperLost("the Storm helper serves the process that started it only")
        try:
            _send(self._requests, (function, args))
        except OSError:
            raise HelperLost(f"the Storm helper process {self.pid} is gone") from None
        self._sent += 1
        return self._sent

    def result(self, ticket: int) -> Any:
        """The result of the work `ticket` names (its exception re-raised here); replies to
        earlier tickets read meanwhile are kept for their own `result`."""
        while ticket not in self._replies_kept:
            try:
                reply = _receive(self._replies)
            except OSError:
                reply = None
            if reply is None:
                raise HelperLost(f"the Storm helper process {self.pid} is gone")
            self._received += 1
            self._replies_kept[self._received] = reply
        succeeded, value = self._replies_kept.pop(ticket)
        if not succeeded:
            raise value
        return value

    def close(self) -> None:
        """End the helper: it sees its request pipe close and exits (not waited for, as it may
        still be importing Storm when a command fails on bad input)."""
        for fd in (self._requests, self._replies):
            with contextlib.suppress(OSError):
                os.close(fd)


def _serve(requests: int, replies: int, preload: tuple[str, ...]) -> int:
    """The helper's loop: import Storm and `preload`, then answer until the request pipe closes."""
    from adaptation_manager.planning.budget import worker_init
    worker_init()  # as a Storm worker: Ctrl-C is the command's, and it dies with the command
    devnull = os.open(os.devnull, os.O_RDWR)
    for fd in (0, 1, 2):  # a caller reading the command's output must not wait for the helper
        os.dup2(devnull, fd)
    os.close(devnull)
    import importlib

    from adaptation_manager.planning.storm import import_storm
    import_storm()
    for module in preload:
        importlib.import_module(module)
    while True:
        try:
            request = _receive(requests)
        except Exception as exc:  # a request that does not unpickle here: the command raises it
            _send(replies, (False, exc))
            continue
        if request is None:
            return 0
        function, args = request
        try:
            reply: tuple[bool, Any] = (True, function(*args))
        except Exception as exc:  # the command raises it
            reply = (False, exc)
        _send(replies, reply)


def _send(fd: int, value: object) -> None:
    data = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
    view = memoryview(_LENGTH.pack(len(data)) + data)
    while view:
        view = view[os.write(fd, view):]


def _receive(fd: int) -> Any:
    """The next value, or None when the other end closed."""
    header = _read_exactly(fd, _LENGTH.size)
    if header is None:
        return None
    body = _read_exactly(fd, _LENGTH.unpack(header)[0])
    return None if body is None else pickle.loads(body)


def _read_exactly(fd: int, size: int) -> bytes | None:
    chunks = []
    while size:
        chunk = os.read(fd, min(size, 1 << 20))
        if not chunk:
            return None
        chunks.append(chunk)
        size -= len(chunk)
    return b"".join(chunks)
