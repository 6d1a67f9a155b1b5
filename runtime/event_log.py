"""The engine's events as structlog lines, each carrying what it concerns.

One listener on the event bus: every event becomes a log line named after its kind
(`plan_found`, `effect_failed`), with the intention, operation and plan it concerns as
key-value pairs. How the lines are rendered (console on a terminal, JSON lines to a file)
is configured by the command line, not here.
"""

from __future__ import annotations

from typing import Any

import structlog

from seqplan.runtime import events as ev

_WARNINGS = (ev.EffectFailed, ev.EngineError, ev.PlanFailed, ev.Unexpected, ev.EventsDropped)
_DEBUG = (ev.StateChanged, ev.GoalsSent, ev.TransitionTaken, ev.EffectObserved, ev.PlanRequested)


class EventLogger:
    """Call it with each event (`bus.listen(EventLogger())`)."""

    def __init__(self, logger: Any | None = None) -> None:
        self._log = logger if logger is not None else structlog.get_logger("seqplan.engine")

    def __call__(self, event: ev.Event) -> None:
        data = event.data()
        name = data.pop("event")
        if isinstance(event, _WARNINGS):
            self._log.warning(name, **data)
        elif isinstance(event, _DEBUG):
            self._log.debug(name, **data)
        else:
            self._log.info(name, **data)
