"""The caller's side of the NuSMV worker: start it lazily, reuse it, kill it, start it again.

One `NusmvProcess` per backend instance serialises its requests (a lock: NuSMV is not thread
safe, and one process serves one request at a time). A request that outlives its budget or
whose `CancelToken` is cancelled kills the process, so nothing of NuSMV's can hang the
caller; the next request starts a fresh one and loads the model again. If NuSMV dies on its
own, the caller gets a `BackendError` with what NuSMV printed last.
"""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any

from seqplan import scratch
from seqplan.protocols import BackendError, Cancelled, CancelToken


class NusmvUserError(BackendError):
    """NuSMV rejected the generated text (a parse, type or flattening error)."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(f"{kind}: {message}")
        self.kind = kind
        self.message = message


def nusmv_available() -> bool:
    """Whether pynusmv is installed (the worker imports it; this process never does)."""
    import importlib.util

    return importlib.util.find_spec("pynusmv") is not None


class NusmvProcess:
    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._process: subprocess.Popen[bytes] | None = None
        self._conn: Connection | None = None
        self._log = str(scratch.folder() / f"nusmv-{id(self)}.log")
        self._loaded: str | None = None
        self._closed = False
        self._current: CancelToken | None = None
        """The token of the request being served (`cancel` cancels it)."""
        self.starts = 0
        """How many worker processes were started (tests look)."""
        self.loads = 0
        """How many models were loaded into a worker."""

    def request(
        self,
        op: str,
        *args: Any,
        deadline: float | None = None,
        progress: Callable[[Any], None] | None = None,
        model: str | None = None,
        cancel: CancelToken | None = None,
    ) -> Any:
        """Send one request and wait for its answer (loading `model` first if it is not the
        one the worker has); `progress` receives the worker's interim reports. Raises
        `Cancelled` when `cancel` is (or gets) cancelled or the deadline passes."""
        token = cancel or CancelToken()
        with self._lock:
            if token.cancelled:  # before anything is started or loaded
                raise Cancelled("cancelled")
            self._current = token
            try:
                conn = self._ensure()
                if model is not None and model != self._loaded:
                    self._loaded = None
                    self.loads += 1
                    self._call(conn, ("load", model), deadline, None, token)
                    self._loaded = model
                return self._call(conn, (op, *args), deadline, progress, token)
            finally:
                self._current = None

    def _call(
        self,
        conn: Connection,
        message: tuple[Any, ...],
        deadline: float | None,
        progress: Callable[[Any], None] | None,
        token: CancelToken,
    ) -> Any:
        conn.send(message)
        while True:
            wait = 0.05 if deadline is None else max(0.0, min(0.05, deadline - time.monotonic()))
            try:
                ready = conn.poll(wait)
            except (EOFError, OSError):
                ready = True
            if token.cancelled:
                self.stop()
                raise Cancelled("cancelled")
            if not ready:
                if deadline is not None and time.monotonic() >= deadline:
                    self.stop()
                    raise Cancelled("the time budget ran out")
                continue
            try:
                reply = conn.recv()
            except (EOFError, OSError):
                raise self._crashed() from None
            if reply[0] == "progress":
                if progress is not None:
                    progress(reply[1])
                continue
            if reply[0] == "error":
                _, kind, text, trace = reply
                if kind.startswith("NuSMV"):
                    raise NusmvUserError(kind, text)
                raise BackendError(f"the NuSMV worker failed: {kind}: {text}\n{trace}")
            return reply[1]

    def cancel(self) -> None:
        """From another thread: the running request, if any, stops soon (the worker is
        killed); a request that starts later is not affected."""
        current = self._current
        if current is not None:
            current.cancel()

    def start(self) -> None:
        """Start the worker now (at start-up), not on the first request."""
        with self._lock:
            self._ensure()

    def _ensure(self) -> Connection:
        if self._process is not None and self._process.poll() is None and self._conn is not None:
            return self._conn
        self.stop()
        if not nusmv_available():
            raise BackendError(
                "pynusmv is not installed: run `make setup` (scripts/install_nusmv.sh builds it)"
            )
        # a fresh interpreter, not multiprocessing's spawn: that would import the caller's
        # main module again, and NuSMV must not share a process with anything else
        ours, theirs = socket.socketpair()
        command = [sys.executable, "-m", "seqplan.backends.nusmv.worker"]
        process = scratch.popen(
            [*command, str(theirs.fileno()), self._log],
            pass_fds=(theirs.fileno(),),
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        theirs.close()
        parent = Connection(ours.detach())
        self._process, self._conn = process, parent
        self._loaded, self._closed = None, False
        self.starts += 1
        return parent

    def _crashed(self) -> BackendError:
        code = None
        if self._process is not None:
            with contextlib.suppress(subprocess.TimeoutExpired):
                code = self._process.wait(timeout=2)
        self.stop()
        said = _tail(self._log)
        return BackendError(
            f"NuSMV stopped (exit code {code})" + (f": {said}" if said else " without a message")
        )

    def stop(self) -> None:
        """Kill the worker (if any); the next request starts a new one."""
        if self._conn is not None:
            self._conn.close()
        if self._process is not None:
            scratch.release(self._process)
        self._process, self._conn, self._loaded = None, None, None

    def close(self) -> None:
        """Stop the worker and remove its log (what is left at exit, `seqplan.scratch`
        removes)."""
        self.stop()
        with contextlib.suppress(OSError):
            os.unlink(self._log)
        self._closed = True

    def __del__(self) -> None:
        # at interpreter exit, module globals (`contextlib`, `os`) may already be None, so
        # nothing may escape from here; a worker left then is ended by `seqplan.scratch`'s
        # exit handler and its parent-death signal
        if getattr(self, "_closed", True):
            return
        try:  # noqa: SIM105 - `contextlib` itself may be gone
            self.close()
        except Exception:
            pass


def _tail(path: str, lines: int = 8) -> str:
    try:
        with open(path, errors="replace") as file:
            text = file.read()
    except OSError:
        return ""
    kept = [line.strip() for line in text.splitlines() if line.strip()]
    return " / ".join(kept[-lines:])
