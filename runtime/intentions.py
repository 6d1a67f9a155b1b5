"""Intentions as the engine keeps them: one record per instance (SEMANTICS §7).

An intention can be started again for the next product, so what the engine tracks is an
instance: its number, its state (`waiting`, `executing`, `done`, `error`, `cancelled`), why
it is in that state, since when, and the operations that have completed in it (for
`before`). One instance of an intention executes at a time; the next one waits.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from seqplan.model import Intention

FINISHED = frozenset({"done", "cancelled"})
"""States an instance never leaves."""
UNFINISHED = frozenset({"waiting", "executing", "error"})


@dataclass
class IntentionRun:
    number: int
    """Counts instances across the whole engine, from 1."""
    intention: Intention
    state: str = "waiting"
    reason: str = ""
    since: float = 0.0
    completed: set[str] = field(default_factory=set)

    @property
    def name(self) -> str:
        return self.intention.name

    @property
    def finished(self) -> bool:
        return self.state in FINISHED

    @property
    def label(self) -> str:
        return f"{self.name}#{self.number}"
