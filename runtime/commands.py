"""Operator commands: what a person may do to a running cell (SEMANTICS §7), as data.

The engine answers each one (`Engine.command`): accepted, with what it changed, or refused
with the reason, and then nothing changed. Every answer is an event (`CommandAnswered`), so
the log, the journal and the dashboard see who did what, when and why.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum

from seqplan.domains import Value


class Action(StrEnum):
    HOLD = "hold"
    """An operation: it does not start, or, executing, stops being planned for (blocked)."""
    RELEASE = "release"
    PAUSE = "pause"
    """The whole cell (`target` "cell"): no new controlled steps; effects still watched."""
    RESUME = "resume"
    START = "start"
    """A new instance of an intention."""
    CANCEL = "cancel"
    """An intention's unfinished instances (by name), or one (by `#number`)."""
    RESTART = "restart"
    """Cancel an intention's unfinished instances and start a new one."""
    CORRECT = "correct"
    """Estimated or decision variables the controller believes wrongly (`values`)."""
    CLEAR = "clear"
    """A failed effect: planned with again."""
    ACK = "ack"
    """A person's work (an effect of an `operator: true` resource) acknowledged as done:
    its measured writes are taken as if a sensor had seen them."""
    CONFIRM = "confirm"
    """A maintenance step an operator does (or did) by hand: its goal, estimated and decision
    writes are applied, its measured writes awaited (SEMANTICS §10)."""


CELL = "cell"
"""The target of pause and resume."""


@dataclass(frozen=True)
class Command:
    action: Action
    target: str = ""
    """The operation, intention (or `#number`), effect, maintenance transition, or `cell`;
    empty for correct."""
    values: Mapping[str, Value] = field(default_factory=dict)
    """For correct: each variable's true value."""
    by: str = "operator"
    why: str = ""

    def describe(self) -> str:
        what = self.target or ", ".join(f"{k}={v}" for k, v in self.values.items())
        return f"{self.action.value} {what}"


@dataclass(frozen=True)
class Answer:
    accepted: bool
    changed: tuple[str, ...] = ()
    """What the command changed, in words, one item each."""
    refusal: str = ""
    """Why it was refused (and so changed nothing)."""

    def __str__(self) -> str:
        if not self.accepted:
            return f"refused: {self.refusal}"
        return "; ".join(self.changed) or "nothing to change"


def refused(reason: str) -> Answer:
    return Answer(False, refusal=reason)
