"""Observing effects in measured updates (SEMANTICS §8 step 1).

The world does not say which effect it performed; the runner infers it. A changed measured
variable is explained by an effect already in progress that writes that value (matched
against the state it started in), or else by an effect whose guard holds in the controller's
state and which writes that value; what neither explains is an unexpected event, and the
measured value is taken as truth anyway. Once an explained effect has been seen to write
all its measured variables it is observed and its estimated writes are applied.

Explaining repeats until nothing more is explained, each new effect starting in the state
left by the ones before it: so an update in which a product left one sensor and reached the
next (depart, then arrive) is two observed effects, not one effect and a surprise.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from seqplan.domains import Value
from seqplan.model import VarKind
from seqplan.runtime.progress import PlanProgress
from seqplan.runtime.runner_state import EffectInProgress
from seqplan.system import CompiledTransition, State, System


@dataclass(frozen=True)
class Expected:
    """What an effect writes, computed in the state it starts in."""

    values: Mapping[str, Value]
    """Fixed writes: variable → value."""
    free: frozenset[str]
    """`x := ?` writes: any value the world picks."""

    def explains(self, variable: str, value: Value) -> bool:
        return variable in self.free or self.values.get(variable, _ABSENT) == value


_ABSENT = object()


def expected_writes(system: System, effect: CompiledTransition, start: State) -> Expected | None:
    """The effect's writes from `start`; None where its guard is false or a value would leave
    its domain (there it cannot happen)."""
    if not effect.guard(start):
        return None
    values: dict[str, Value] = {}
    for target, value_of in effect.fixed:
        value = value_of(start)
        if not system.domains[target].contains(value):
            return None
        values[target] = value
    return Expected(values, frozenset(effect.free))


def measured_writes(system: System, effect: CompiledTransition) -> frozenset[str]:
    found = system.measured_writes.get(effect.name)
    if found is not None:
        return found
    model_vars = system.model.variables
    return frozenset(w for w in effect.transition.writes if model_vars[w].kind is VarKind.MEASURED)


@dataclass(frozen=True)
class ObservedEffect:
    """An effect seen to complete: all its measured writes hold."""

    effect: str
    step: int | None
    """The plan step it was (its earliest pending step), or None when the plan has none."""
    started: float
    """When its first write was seen; `at - started` is how long it took to be seen whole."""
    at: float
    in_order: bool = True
    """False when its step was not ready yet (effects out of order) or it had no step in a
    running plan: the rest of the plan must be checked."""


@dataclass(frozen=True)
class UnexpectedEvent:
    """A measured change no enabled or in-progress effect explains; the value is taken as
    truth."""

    variable: str
    before: Value
    after: Value


@dataclass(frozen=True)
class Observation:
    state: State
    in_progress: tuple[EffectInProgress, ...]
    progress: PlanProgress | None
    observed: tuple[ObservedEffect, ...]
    unexpected: tuple[UnexpectedEvent, ...]


def check_updates(system: System, updates: Mapping[str, Value]) -> None:
    """Measured updates name measured variables and carry values of their domains; anything
    else is a driver's bug, reported rather than absorbed into the controller's state."""
    for name, value in updates.items():
        variable = system.model.variables.get(name)
        if variable is None:
            raise ValueError(f"measured update for an unknown variable {name!r}")
        if variable.kind is not VarKind.MEASURED:
            raise ValueError(f"{name} is a {variable.kind.value} variable, not measured")
        if not variable.domain.contains(value):
            raise ValueError(f"{value!r} is not a value of {name} ({variable.domain})")


def observe(
    system: System,
    effects: tuple[CompiledTransition, ...],
    state: State,
    updates: Mapping[str, Value],
    in_progress: tuple[EffectInProgress, ...],
    progress: PlanProgress | None,
    now: float,
) -> Observation:
    """Apply measured updates to `state` and infer which effects they show."""
    check_updates(system, updates)
    by_name = {e.name: e for e in effects}
    seen_now = dict(state)
    seen_now.update(updates)
    unexplained = {name for name, value in updates.items() if state[name] != value}
    world = dict(state)  # the state the explained effects have led to so far
    running = list(in_progress)
    observed: list[ObservedEffect] = []

    def expectation(entry: EffectInProgress) -> Expected:
        expected = expected_writes(system, by_name[entry.name], entry.start)
        assert expected is not None, "an effect in progress started where it could happen"
        return expected

    while True:
        # Effects in progress claim the changes they expect.
        for index, entry in enumerate(running):
            expected = expectation(entry)
            claimed = {
                v
                for v in unexplained & measured_writes(system, by_name[entry.name])
                if expected.explains(v, seen_now[v])
            }
            if claimed:
                for v in claimed:
                    world[v] = seen_now[v]
                unexplained -= claimed
                running[index] = EffectInProgress(
                    entry.name, entry.start, entry.started, entry.seen | claimed
                )
        # Effects whose measured writes all hold are observed.
        still: list[EffectInProgress] = []
        for entry in running:
            expected = expectation(entry)
            complete = all(
                v in entry.seen if v in expected.free else seen_now[v] == expected.values[v]
                for v in measured_writes(system, by_name[entry.name])
            )
            if not complete:
                still.append(entry)
                continue
            for target, value in expected.values.items():
                if system.model.variables[target].kind is not VarKind.MEASURED:
                    world[target] = value
            step = None
            in_order = progress is None
            if progress is not None:
                step = progress.earliest_pending(entry.name)
                if step is not None:
                    in_order = progress.ready(step)
                    progress = progress.happened(step)
            observed.append(ObservedEffect(entry.name, step, entry.started, now, in_order))
        running = still
        # One new effect explains some of what is left, then the loop goes round again.
        started = _best_new_effect(system, effects, world, seen_now, unexplained, running, progress)
        if started is None:
            break
        running.append(EffectInProgress(started, world, now))

    unexpected = tuple(UnexpectedEvent(v, state[v], seen_now[v]) for v in sorted(unexplained))
    for v in unexplained:
        world[v] = seen_now[v]
    return Observation(world, tuple(running), progress, tuple(observed), unexpected)


def _candidates(
    system: System, effects: tuple[CompiledTransition, ...], unexplained: set[str]
) -> list[tuple[int, CompiledTransition]]:
    """The effects (with their model order) that write one of the unexplained variables:
    from the system's index when `effects` are its watched effects, else all of them."""
    if effects is not system.watched_effects:
        return list(enumerate(effects))
    index = system.effects_writing
    orders = sorted({order for v in unexplained for order in index.get(v, ())})
    return [(order, effects[order]) for order in orders]


def _best_new_effect(
    system: System,
    effects: tuple[CompiledTransition, ...],
    world: State,
    seen_now: State,
    unexplained: set[str],
    running: list[EffectInProgress],
    progress: PlanProgress | None,
) -> str | None:
    """The effect to start: one the plan waits for first, then the one explaining the most
    changes, then the first in model order."""
    busy = {e.name for e in running}
    best: tuple[int, int, int] | None = None
    best_name: str | None = None
    for order, effect in _candidates(system, effects, unexplained):
        if effect.name in busy:
            continue
        writes = unexplained & measured_writes(system, effect)
        if not writes:  # before the guard: most effects write none of the changes
            continue
        expected = expected_writes(system, effect, world)
        if expected is None:
            continue
        explained = [v for v in writes if expected.explains(v, seen_now[v])]
        if not explained:
            continue
        awaited = progress is not None and progress.awaited_step(effect.name) is not None
        rank = (0 if awaited else 1, -len(explained), order)
        if best is None or rank < best:
            best, best_name = rank, effect.name
    return best_name
