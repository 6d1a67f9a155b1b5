"""What the dashboard keeps of the event stream between redraws.

Folding an event is cheap (no widget is touched), so a flood of events costs the UI nothing
but this; the panels are redrawn from the digest and the engine's state at the app's steady
rate, and a table whose rows did not change is not touched.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from seqplan.runtime import events as ev
from seqplan.tui.run import describe

LOG_LINES = 500
"""Log lines kept, and shown in the log panel (the oldest go first)."""
PLAN_TIMES = 60
"""Planning times kept for the plot."""
FLASH_SECONDS = 1.5
"""How long a variable that just changed stays highlighted."""


@dataclass(frozen=True)
class LogLine:
    seq: int
    """Counts the lines from 1: a line's key in the log table."""
    at: float
    kind: str
    text: str


class Digest:
    """Log lines, planning times, recent changes, work instructions and errors."""

    def __init__(self) -> None:
        self.log: deque[LogLine] = deque(maxlen=LOG_LINES)
        self.plan_times: deque[float] = deque(maxlen=PLAN_TIMES)
        """Milliseconds of each planning call, oldest first."""
        self.changed_at: dict[str, float] = {}
        """Variable → the engine time it last changed."""
        self.instructions: dict[str, ev.WorkInstruction] = {}
        """Operator resource → its current work instruction."""
        self.errors: deque[ev.EngineError] = deque(maxlen=20)
        self.events = 0
        self.dropped = 0
        self.started = False
        self.stopped: str | None = None

    def fold(self, event: ev.Event) -> None:
        self.events += 1
        if isinstance(event, ev.StateChanged):
            for name in event.changes:
                self.changed_at[name] = event.at
        elif isinstance(event, ev.PlanFound | ev.PlanFailed):
            self.plan_times.append(event.seconds * 1000)
        elif isinstance(event, ev.WorkInstruction):
            self.instructions[event.resource] = event
        elif isinstance(event, ev.EffectObserved):
            self._work_seen(event.effect)
        elif isinstance(event, ev.EngineError):
            self.errors.append(event)
        elif isinstance(event, ev.EventsDropped):
            self.dropped += event.count
        elif isinstance(event, ev.EngineStarted):
            self.started = True
        elif isinstance(event, ev.EngineStopped):
            self.stopped = event.reason
        line = describe(event)
        if line is not None:
            self.log.append(LogLine(self.events, event.at, event.kind, line))

    def _work_seen(self, effect: str) -> None:
        """An instruction is done once the work it expects first has been seen."""
        for resource, instruction in list(self.instructions.items()):
            if instruction.expected and instruction.expected[0] == effect:
                del self.instructions[resource]

    def just_changed(self, name: str, now: float) -> bool:
        at = self.changed_at.get(name)
        return at is not None and now - at < FLASH_SECONDS

    def last_plan_ms(self) -> float | None:
        return self.plan_times[-1] if self.plan_times else None
