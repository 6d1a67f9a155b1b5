"""The engine's one typed event stream, and the bus that hands it to subscribers.

Everything the engine does that anyone may want to know is an `Event`: the CLI prints them,
the logger writes them, tests assert on them and the dashboard draws them. The engine never
waits for a subscriber: each subscription has a bounded queue, consecutive state changes are
merged into one, and what does not fit is dropped and counted, and the subscriber is told how
many it missed (`EventsDropped`) before its next event.
"""

from __future__ import annotations

import asyncio
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any, ClassVar

from seqplan.domains import Value


@dataclass(frozen=True)
class Event:
    """Something the engine did or saw, at `at` seconds of the engine's clock."""

    at: float
    kind: ClassVar[str] = "event"

    def data(self) -> dict[str, Any]:
        """The event as plain data (JSON-ready): its kind and its fields."""
        found: dict[str, Any] = {"event": self.kind}
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, frozenset):
                value = sorted(value)
            elif isinstance(value, tuple):
                value = list(value)
            elif isinstance(value, Mapping):
                value = dict(value)
            found[f.name] = value
        return found


@dataclass(frozen=True)
class StateChanged(Event):
    """Variables that changed value (merged while a subscriber lags)."""

    changes: Mapping[str, Value] = field(default_factory=dict)
    kind: ClassVar[str] = "state_changed"


@dataclass(frozen=True)
class TransitionTaken(Event):
    """The runner took a controlled or automatic transition (`step`: its plan step)."""

    transition: str = ""
    transition_kind: str = ""
    step: int | None = None
    plan: int = 0
    """The transition plan being followed (0: none)."""
    kind: ClassVar[str] = "transition_taken"


@dataclass(frozen=True)
class EffectObserved(Event):
    """An effect was seen to happen; `seconds` from its first write to its last (for learned
    durations later)."""

    effect: str = ""
    step: int | None = None
    seconds: float = 0.0
    in_order: bool = True
    plan: int = 0
    kind: ClassVar[str] = "effect_observed"


@dataclass(frozen=True)
class EffectFailed(Event):
    """The watchdog gave up on an effect: it is switched off for planning."""

    effect: str = ""
    timeout: float | None = None
    kind: ClassVar[str] = "effect_failed"


@dataclass(frozen=True)
class EffectCleared(Event):
    """A failed effect may be planned with again (its guard was false, or it happened)."""

    effect: str = ""
    kind: ClassVar[str] = "effect_cleared"


@dataclass(frozen=True)
class GoalsSent(Event):
    """Goal values sent to a resource's driver."""

    resource: str = ""
    values: Mapping[str, Value] = field(default_factory=dict)
    kind: ClassVar[str] = "goals_sent"


@dataclass(frozen=True)
class PlanRequested(Event):
    """A planner was asked: `role` (operations, transitions, alone, recheck), why; `plan`
    numbers the request, and the answer carries the same number."""

    plan: int = 0
    role: str = ""
    reason: str = ""
    subject: str = ""
    """The operation or intention the request concerns, if one."""
    kind: ClassVar[str] = "plan_requested"


@dataclass(frozen=True)
class PlanFound(Event):
    plan: int = 0
    role: str = ""
    reason: str = ""
    subject: str = ""
    mode: str = ""
    length: int = 0
    seconds: float = 0.0
    steps: tuple[str, ...] = ()
    kind: ClassVar[str] = "plan_found"


@dataclass(frozen=True)
class PlanFailed(Event):
    """No plan (`status` no_plan) or no answer in time (`unknown`); `why` in words."""

    plan: int = 0
    role: str = ""
    reason: str = ""
    subject: str = ""
    status: str = ""
    why: str = ""
    seconds: float = 0.0
    kind: ClassVar[str] = "plan_failed"


@dataclass(frozen=True)
class OperationChanged(Event):
    operation: str = ""
    before: str = ""
    after: str = ""
    reason: str = ""
    kind: ClassVar[str] = "operation_changed"


@dataclass(frozen=True)
class IntentionChanged(Event):
    intention: str = ""
    instance: int = 0
    before: str = ""
    after: str = ""
    reason: str = ""
    kind: ClassVar[str] = "intention_changed"


@dataclass(frozen=True)
class OperationBlocked(Event):
    """An operation waits for something outside it (`reason`), or no longer does (``)."""

    operation: str = ""
    reason: str = ""
    kind: ClassVar[str] = "operation_blocked"


@dataclass(frozen=True)
class Unexpected(Event):
    """A measured change no effect explains, or a transition the plan did not expect."""

    variable: str = ""
    before: Value | None = None
    after: Value | None = None
    transition: str = ""
    kind: ClassVar[str] = "unexpected"


@dataclass(frozen=True)
class AvailabilityChanged(Event):
    resource: str = ""
    available: bool = True
    kind: ClassVar[str] = "availability_changed"


@dataclass(frozen=True)
class EngineError(Event):
    """Something that stops progress and needs a person: a livelock, a violated
    specification, a planner that failed."""

    message: str = ""
    subject: str = ""
    kind: ClassVar[str] = "error"


@dataclass(frozen=True)
class ModelChanged(Event):
    """The engine was given a new model (SEMANTICS §11): what it adds and removes, or why
    it was refused (and the old model runs on)."""

    accepted: bool = True
    by: str = ""
    added: tuple[str, ...] = ()
    removed: tuple[str, ...] = ()
    refusal: str = ""
    kind: ClassVar[str] = "model_changed"


@dataclass(frozen=True)
class WorkInstruction(Event):
    """Goal values for a person (an `operator: true` resource, SEMANTICS §7), shown as work
    instructions instead of sent to a device: who, what (the instruction), and what the
    plan now expects them to do (their effects, in order, with their descriptions)."""

    resource: str = ""
    who: str = ""
    instruction: str = ""
    values: Mapping[str, Value] = field(default_factory=dict)
    expected: tuple[str, ...] = ()
    texts: tuple[str, ...] = ()
    where: Mapping[str, Value] = field(default_factory=dict)
    """Where the plan has the person when that work is done: the resource's measured
    variables that it changes (`operator.at: left`)."""
    kind: ClassVar[str] = "work_instruction"


@dataclass(frozen=True)
class Suggested(Event):
    """Maintenance an operator could do by hand to bring `operation` back from error
    (SEMANTICS §10): the maintenance steps of a recovery plan, in order, each with its
    description and the plan steps it unblocks. Nothing happens until one is confirmed."""

    operation: str = ""
    steps: tuple[str, ...] = ()
    texts: tuple[str, ...] = ()
    unblocks: tuple[tuple[str, ...], ...] = ()
    plan: tuple[str, ...] = ()
    violated: tuple[str, ...] = ()
    """For the way back to a state where every specification holds: the specifications the
    world violated (and `operation` is empty)."""
    kind: ClassVar[str] = "suggested"


@dataclass(frozen=True)
class MaintenanceDone(Event):
    """A confirmed maintenance step has happened: its measured writes were seen."""

    transition: str = ""
    kind: ClassVar[str] = "maintenance_done"


@dataclass(frozen=True)
class Explained(Event):
    """Why something does not go on (`Engine.why_not`): asked for, or when an operation or
    intention goes to error or an operation is blocked. `answer` is `WhyNot.data()`."""

    subject: str = ""
    status: str = ""
    answer: Mapping[str, Any] = field(default_factory=dict)
    kind: ClassVar[str] = "explained"


@dataclass(frozen=True)
class EngineStarted(Event):
    """Drivers started, planners built, first readings taken: the engine runs from now."""

    kind: ClassVar[str] = "started"


@dataclass(frozen=True)
class CommandAnswered(Event):
    """An operator's command (SEMANTICS §7): who gave it, what, why, and the answer: what
    it changed, or why it was refused (nothing changed then)."""

    command: str = ""
    target: str = ""
    by: str = ""
    why: str = ""
    accepted: bool = True
    changed: tuple[str, ...] = ()
    refusal: str = ""
    kind: ClassVar[str] = "command"


@dataclass(frozen=True)
class EngineStopped(Event):
    reason: str = ""
    kind: ClassVar[str] = "stopped"


@dataclass(frozen=True)
class EventsDropped(Event):
    """A lagging subscriber missed `count` events."""

    count: int = 0
    kind: ClassVar[str] = "events_dropped"


class Subscription:
    """A bounded queue of events for one subscriber; iterate it with `async for`."""

    def __init__(self, bus: EventBus, maxsize: int) -> None:
        self._bus = bus
        self._maxsize = maxsize
        self._queue: deque[Event] = deque()
        self._dropped = 0
        self._ready = asyncio.Event()
        self.closed = False

    def put(self, event: Event) -> None:
        last = self._queue[-1] if self._queue else None
        if isinstance(event, StateChanged) and isinstance(last, StateChanged):
            self._queue[-1] = replace(last, at=event.at, changes={**last.changes, **event.changes})
        elif len(self._queue) >= self._maxsize:
            self._dropped += 1
        else:
            self._queue.append(event)
        self._ready.set()

    def get_nowait(self) -> Event | None:
        if self._dropped:
            at = self._queue[0].at if self._queue else 0.0
            count, self._dropped = self._dropped, 0
            return EventsDropped(at, count)
        if self._queue:
            return self._queue.popleft()
        self._ready.clear()
        return None

    async def get(self) -> Event | None:
        """The next event; None once the subscription is closed and drained."""
        while True:
            event = self.get_nowait()
            if event is not None:
                return event
            if self.closed:
                return None
            await self._ready.wait()

    def __aiter__(self) -> Subscription:
        return self

    async def __anext__(self) -> Event:
        event = await self.get()
        if event is None:
            raise StopAsyncIteration
        return event

    def close(self) -> None:
        self.closed = True
        self._ready.set()
        self._bus.unsubscribe(self)


class EventBus:
    """Publishes each event to every listener (synchronous, must be quick: the logger, a
    test's recorder) and every subscription (bounded queues, for slow readers)."""

    def __init__(self) -> None:
        self._listeners: list[Callable[[Event], None]] = []
        self._subscriptions: list[Subscription] = []

    def listen(self, listener: Callable[[Event], None]) -> None:
        self._listeners.append(listener)

    def subscribe(self, maxsize: int = 1000) -> Subscription:
        subscription = Subscription(self, maxsize)
        self._subscriptions.append(subscription)
        return subscription

    def unsubscribe(self, subscription: Subscription) -> None:
        if subscription in self._subscriptions:
            self._subscriptions.remove(subscription)

    def publish(self, event: Event) -> None:
        for listener in self._listeners:
            listener(event)
        for subscription in self._subscriptions:
            subscription.put(event)

    def close(self) -> None:
        for subscription in list(self._subscriptions):
            subscription.close()


def _kinds() -> dict[str, type[Event]]:
    found: dict[str, type[Event]] = {}
    pending: list[type[Event]] = [Event]
    while pending:
        cls = pending.pop()
        found[cls.kind] = cls
        pending.extend(cls.__subclasses__())
    return found


def from_data(data: Mapping[str, Any]) -> Event | None:
    """An event from `Event.data()` (a journal's, a JSON line's); None for a kind this
    version does not know. Lists come back as tuples, as the events hold them."""
    cls = _kinds().get(str(data.get("event", "")))
    if cls is None:
        return None
    names = {f.name for f in fields(cls)}
    values = {k: tuple(v) if isinstance(v, list) else v for k, v in data.items() if k in names}
    make: Callable[..., Event] = cls
    try:
        return make(**values)
    except TypeError:
        return None
