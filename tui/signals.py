"""The signals that stop a running cell, and what the cell says it stopped for.

`seqplan run` and `seqplan dashboard` both bring the cell to rest on one of these (SEMANTICS
§9, stopping) and then exit with 128 + the signal's number (130, 143, 129, 131), as a shell
reports a process a signal ended.
"""

from __future__ import annotations

import signal

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT)


def stop_reason(signum: int) -> str:
    """As before for Ctrl-C and SIGTERM, the signal's name else."""
    if signum == signal.SIGINT:
        return "interrupted"
    if signum == signal.SIGTERM:
        return "terminated"
    return f"terminated ({signal.Signals(signum).name})"


def catchable(signum: int) -> bool:
    """Not ignored: `nohup seqplan ...` stays immune to SIGHUP."""
    return signal.getsignal(signum) is not signal.SIG_IGN
