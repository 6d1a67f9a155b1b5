"""What a controller and its devices say to each other over MQTT: where, in what form, in
what order.

One cell's topics (`PREFIX` is `seqplan`):

    seqplan/<cell>/<resource>/measured/<variable>   device → controller   retained, QoS 1
    seqplan/<cell>/<resource>/goal/<variable>       controller → device   retained, QoS 1
    seqplan/<cell>/<resource>/heartbeat             device → controller   QoS 0
    seqplan/<cell>/controller/heartbeat             controller → devices  QoS 0
    seqplan/<cell>/controller/status                retained: online, stopped, lost (the will)
    seqplan/<cell>/engine/state                     retained: the engine's state, as JSON
    seqplan/<cell>/engine/events                    QoS 1: every event, as JSON
    seqplan/<cell>/commands/<user>                  operator → engine     QoS 1
    seqplan/<cell>/answers/<user>                   engine → operator     QoS 1

Every value travels as `{"value": v, "session": s, "seq": n, "sent": t}`. QoS 1 delivers at
least once and a reconnecting subscriber gets the retained value again, so a receiver keeps
the newest (session, seq) it applied per topic and drops anything not newer (`Sequencer`):
nothing is applied twice or out of order. `session` is the sender's start in nanoseconds of
the wall clock, so a restarted sender's messages are newer than its previous life's; `sent`
(wall-clock seconds) is for people and measurements, never for ordering.
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from seqplan.domains import Value
from seqplan.model import Model, VarKind
from seqplan.runtime.network.refusals import Refusals

PREFIX = "seqplan"
CONTROLLER = "controller"
"""The reserved name under a cell for the controller's own topics (no resource may use it)."""
ONLINE, STOPPED, LOST = "online", "stopped", "lost"


class WireError(ValueError):
    """A message that is not what the topic says it should be (logged and dropped)."""


@dataclass(frozen=True)
class Topics:
    cell: str

    @property
    def root(self) -> str:
        return f"{PREFIX}/{self.cell}"

    def measured(self, resource: str, variable: str) -> str:
        return f"{self.root}/{resource}/measured/{variable}"

    def goal(self, resource: str, variable: str) -> str:
        return f"{self.root}/{resource}/goal/{variable}"

    def heartbeat(self, resource: str) -> str:
        return f"{self.root}/{resource}/heartbeat"

    @property
    def controller_heartbeat(self) -> str:
        return f"{self.root}/{CONTROLLER}/heartbeat"

    @property
    def controller_status(self) -> str:
        return f"{self.root}/{CONTROLLER}/status"

    def sync(self, token: str) -> str:
        """A topic only the sender reads: its own message coming back says that everything
        retained before it has been delivered."""
        return f"{self.root}/{CONTROLLER}/sync/{token}"

    @property
    def state(self) -> str:
        return f"{self.root}/engine/state"

    @property
    def events(self) -> str:
        return f"{self.root}/engine/events"

    def command(self, user: str) -> str:
        return f"{self.root}/commands/{user}"

    def answer(self, user: str) -> str:
        return f"{self.root}/answers/{user}"

    def parts(self, topic: str) -> tuple[str, ...]:
        """The topic's levels under the cell; () for another cell's or prefix's topic."""
        head = self.root + "/"
        return tuple(topic[len(head) :].split("/")) if topic.startswith(head) else ()


@dataclass(frozen=True)
class Stamp:
    session: int
    seq: int

    def newer_than(self, other: Stamp | None) -> bool:
        return other is None or (self.session, self.seq) > (other.session, other.seq)


class Stamper:
    """The sender's side of the order: one session per process start, one count per
    message."""

    def __init__(self) -> None:
        # the wall clock on purpose: it orders a sender's lives across restarts and processes,
        # where no event loop's clock is shared (the module's docstring)
        self.session = time.time_ns()
        self._seq = 0

    def payload(self, value: object) -> bytes:
        self._seq += 1
        # `sent` is the wall clock too: for people reading the wire, never for ordering
        return json.dumps(
            {"value": value, "session": self.session, "seq": self._seq, "sent": time.time()}
        ).encode()


@dataclass(frozen=True)
class Received:
    value: Any
    stamp: Stamp


def decode(payload: bytes | bytearray | str) -> Received:
    """A stamped payload, or `WireError` saying what is wrong with it."""
    try:
        data = json.loads(payload)
    except (ValueError, UnicodeDecodeError) as error:
        raise WireError(f"not JSON: {error}") from None
    if not isinstance(data, dict) or "value" not in data:
        raise WireError('not a stamped value: expected {"value": …, "session": …, "seq": …}')
    session, seq = data.get("session"), data.get("seq")
    if not isinstance(session, int) or not isinstance(seq, int):
        raise WireError("the session and seq of a stamped value must be integers")
    return Received(data["value"], Stamp(session, seq))


def json_object(payload: bytes | bytearray | str) -> dict[str, Any] | None:
    """The JSON object a message carries; None for anything else (not JSON, not an object)."""
    try:
        data = json.loads(payload)
    except ValueError:  # UnicodeDecodeError included
        return None
    return data if isinstance(data, dict) else None


class Sequencer:
    """The receiver's side of the order: per topic, only what is newer than what was applied."""

    def __init__(self) -> None:
        self._last: dict[str, Stamp] = {}
        self.dropped = 0
        """Messages not newer than what their topic last applied (duplicates, reordered)."""

    def accept(self, topic: str, stamp: Stamp) -> bool:
        if not stamp.newer_than(self._last.get(topic)):
            self.dropped += 1
            return False
        self._last[topic] = stamp
        return True


@dataclass(frozen=True)
class VariableTopic:
    resource: str
    variable: str
    """The full name."""


def variable_topics(model: Model, topics: Topics, kind: VarKind) -> dict[str, VariableTopic]:
    """Topic → variable, for the measured (`kind` MEASURED) or goal variables of every
    resource: the names a receiver accepts, so a message on any other topic is refused."""
    found: dict[str, VariableTopic] = {}
    section = topics.measured if kind is VarKind.MEASURED else topics.goal
    for resource in model.resources:
        for variable in resource.variables:
            if variable.kind is kind:
                found[section(resource.name, variable.local_name)] = VariableTopic(
                    resource.name, variable.name
                )
    return found


def checked_value(model: Model, name: str, value: object) -> Value:
    """`value` if it is in the variable's domain (JSON gives bool, int and str as they are)."""
    domain = model.variables[name].domain
    if not isinstance(value, bool | int | str) or not domain.contains(value):
        raise WireError(f"{value!r} is not a value of {name} ({domain})")
    return value


def stamped_value(model: Model, target: VariableTopic, payload: bytes) -> tuple[Value, Stamp]:
    """The payload's value for `target`, checked against its domain, and its stamp;
    `WireError` saying what is wrong otherwise."""
    received = decode(payload)
    return checked_value(model, target.variable, received.value), received.stamp


class Inbox:
    """A receiver's variable topics: which topic is which variable, in what order their
    values were applied, and what was refused (`what`: "measured" or "goal", in words)."""

    def __init__(
        self, model: Model, topics: Mapping[str, VariableTopic], refused: Refusals, what: str
    ) -> None:
        self.model = model
        self.topics = topics
        self.refused = refused
        self.sequencer = Sequencer()
        self._what = what

    def take(self, topic: str, payload: bytes) -> tuple[VariableTopic, Value, bool] | None:
        """The variable, its value and whether it is newer than the last one applied; None
        (refused and logged) for a topic that is not a variable of the resource it names,
        or a payload that is not a value of it."""
        target = self.topics.get(topic)
        if target is None:
            self.refused.add(topic, f"not a {self._what} variable of the resource the topic names")
            return None
        try:
            value, stamp = stamped_value(self.model, target, payload)
        except WireError as error:
            self.refused.add(topic, str(error))
            return None
        return target, value, self.sequencer.accept(topic, stamp)
