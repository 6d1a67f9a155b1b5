"""This process's temporary folder and child processes, which must not outlive it.

Every temporary file seqplan writes (the SMV text, traces and command scripts of a NuSMV
executable, the pynusmv worker's log) lives in one folder per process, `seqplan-tmp-PID-XXXX`
in the system's temporary directory, removed at exit; the children it starts are killed at
exit. On Linux the kernel also kills a child when seqplan dies of SIGKILL (PR_SET_PDEATHSIG).
A folder whose process is gone (it was killed with SIGKILL) is removed by the next seqplan
process that sweeps: each one does when it starts its command and when it makes its folder.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

PREFIX = "seqplan-tmp-"
_NAME = re.compile(r"seqplan-(?:tmp|nusmv)-(\d+)-")
"""A folder of this module's (`seqplan-tmp-PID-XXXX`), or an older version's worker log."""

_lock = threading.Lock()
_folder: Path | None = None
_folder_pid = 0
"""The process that made `_folder` (a forked child must not remove its parent's)."""
_children: set[subprocess.Popen[Any]] = set()


def _pdeathsig() -> Callable[[], None] | None:
    """prctl(PR_SET_PDEATHSIG, SIGKILL), resolved now: the child calls it between fork and
    exec, where it must not load anything."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        import ctypes

        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None

    def die_with_parent() -> None:
        prctl(1, signal.SIGKILL)  # 1: PR_SET_PDEATHSIG; survives exec

    return die_with_parent


_DIE_WITH_PARENT = _pdeathsig()


def folder() -> Path:
    """This process's temporary folder, made on first use (stale ones are swept then)."""
    global _folder, _folder_pid
    with _lock:
        if _folder is None or _folder_pid != os.getpid():
            sweep()
            _folder = Path(tempfile.mkdtemp(prefix=f"{PREFIX}{os.getpid()}-"))
            _folder_pid = os.getpid()
        return _folder


def sweep(directory: Path | None = None) -> list[Path]:
    """Remove the folders (and old log files) left by seqplan processes that no longer run;
    the paths removed. Only this user's, never a live process's."""
    where = Path(directory or tempfile.gettempdir())
    removed = []
    try:
        entries = list(where.glob("seqplan-*"))
    except OSError:
        return []
    for entry in entries:
        match = _NAME.match(entry.name)
        if match is None or int(match.group(1)) == os.getpid() or _alive(int(match.group(1))):
            continue
        try:
            if entry.lstat().st_uid != os.getuid():
                continue
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry)
            else:
                entry.unlink()
        except OSError:
            continue
        removed.append(entry)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def popen(command: list[str], **options: Any) -> subprocess.Popen[Any]:
    """`subprocess.Popen`, for a child that dies with this process: killed at exit, and on
    Linux by the kernel when this process is killed outright. `release` it once it ended."""
    if _DIE_WITH_PARENT is not None:
        options["preexec_fn"] = _DIE_WITH_PARENT
    process: subprocess.Popen[Any] = subprocess.Popen(command, **options)
    with _lock:
        _children.add(process)
    return process


def release(process: subprocess.Popen[Any]) -> None:
    """Kill the child if it still runs, reap it and forget it."""
    with contextlib.suppress(OSError):
        if process.poll() is None:
            process.kill()
    with contextlib.suppress(subprocess.TimeoutExpired):
        process.wait(timeout=5)
    with _lock:
        _children.discard(process)


def children() -> list[subprocess.Popen[Any]]:
    """The children started and not yet released (tests look)."""
    with _lock:
        return list(_children)


@atexit.register
def cleanup() -> None:
    """Kill every child still running and remove this process's folder: at exit, which every
    signal seqplan catches leads to (`seqplan.tui.cli.main`)."""
    for process in children():
        release(process)
    global _folder
    with _lock:
        path, _folder = (_folder, None) if _folder_pid == os.getpid() else (None, _folder)
    if path is not None:
        shutil.rmtree(path, ignore_errors=True)
