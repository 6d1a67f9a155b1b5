"""What the runner remembers between ticks (SEMANTICS §8), as one immutable value.

Each tick returns a new `RunnerState`; nothing is mutated in place, so a tick can be replayed,
compared and tested without a clock or a loop. The mappings are read-only views of private
copies: a caller cannot change the runner's state behind its back.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType

from seqplan.domains import Value
from seqplan.planning import Plan
from seqplan.runtime.progress import PlanProgress
from seqplan.system import State, System


def _frozen(mapping: Mapping[str, Value]) -> Mapping[str, Value]:
    return MappingProxyType(dict(mapping))


@dataclass(frozen=True)
class EffectInProgress:
    """An effect some of whose measured writes have been seen, but not all of them yet.

    It is matched against the state it started in, not the current one: its first write may
    falsify its own guard, and its writes may arrive in different messages."""

    name: str
    start: State
    """The controller's state when its first write was seen (its guard held there)."""
    started: float
    """When its first write was seen (seconds, the caller's clock)."""
    seen: frozenset[str] = frozenset()
    """Its measured writes seen so far."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _frozen(self.start))


@dataclass(frozen=True)
class FailedEffect:
    """An effect the watchdog gave up on: disabled for planning until its guard has been false
    again (the state it failed in was left) or an operator clears it (`clear_failed`)."""

    name: str
    failed_at: float
    state: State
    """The controller's state when it failed."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "state", _frozen(self.state))


@dataclass(frozen=True)
class RunnerState:
    """The controller's state and everything the tick needs to carry to the next one."""

    state: State
    """Measured values as last received, goal and estimated values as the controller keeps
    them (SEMANTICS §1)."""
    in_progress: tuple[EffectInProgress, ...] = ()
    failed: tuple[FailedEffect, ...] = ()
    waiting: Mapping[str, float] = field(default_factory=dict)
    """Effects the plan waits for, and since when: the watchdog's timers."""
    progress: PlanProgress | None = None
    """The current plan and which of its steps have happened; None: no plan, so the runner
    takes no controlled transition."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "state", _frozen(self.state))
        object.__setattr__(self, "waiting", MappingProxyType(dict(self.waiting)))

    @property
    def failed_names(self) -> frozenset[str]:
        """The failed effects, to switch off in the next planning problem."""
        return frozenset(f.name for f in self.failed)


def initial_runner_state(system: System, state: State | None = None) -> RunnerState:
    """A runner with no plan, in `state` (default: the model's initial state)."""
    start = system.model.initial_state() if state is None else state
    missing = set(system.domains) - set(start)
    if missing:
        raise ValueError(f"the state has no value for {', '.join(sorted(missing))}")
    return RunnerState(state=start)


def start_plan(system: System, runner: RunnerState, plan: Plan | None) -> RunnerState:
    """Follow `plan` from its first step (None: no plan). Effects in progress, failures and
    watchdog timers are kept: a new plan does not reset how long an effect has been awaited."""
    progress = None if plan is None else PlanProgress.start(system, plan)
    return replace(runner, progress=progress)


def clear_failed(runner: RunnerState, name: str) -> RunnerState:
    """An operator clears a failed effect: it may be planned with and is timed afresh."""
    if name not in runner.failed_names:
        raise KeyError(f"{name} has not failed")
    return replace(runner, failed=tuple(f for f in runner.failed if f.name != name))
