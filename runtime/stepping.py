"""The transitions the runner takes itself (SEMANTICS §8 steps 2 and 3).

Automatic transitions fire whenever they are enabled, before anything else, until none is;
controlled ones only when the plan allows them now, each followed by the automatic fixpoint
again. Taking a transition is `System.successors`: the one meaning of "enabled" and "apply".
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from seqplan.domains import Value
from seqplan.model import TransitionKind
from seqplan.runtime.progress import PlanProgress
from seqplan.system import CompiledTransition, State, System


@dataclass(frozen=True)
class Taken:
    """A transition the runner took."""

    transition: str
    kind: TransitionKind
    step: int | None
    """The plan step it was, or None (an automatic transition the plan did not expect)."""
    in_order: bool = True
    """False for an automatic transition of a running plan that was not a ready step of it:
    the rest of the plan must be checked."""


@dataclass(frozen=True)
class Livelock:
    """Automatic transitions kept firing for more than `bound` rounds."""

    bound: int
    transitions: tuple[str, ...]
    """Those that fired in the last round, in model order: the ones that kept firing."""

    def __str__(self) -> str:
        names = ", ".join(self.transitions)
        return f"automatic transitions still firing after {self.bound} rounds: {names}"


@dataclass(frozen=True)
class Stepped:
    state: State
    progress: PlanProgress | None
    taken: tuple[Taken, ...]
    livelock: Livelock | None = None


def successor(
    system: System,
    transition: CompiledTransition,
    state: State,
    recorded: Mapping[str, Value] | None,
) -> dict[str, Value] | None:
    """The state after taking `transition`, or None where it is not enabled. A free action
    (`x := ?`) takes the value `recorded` (the plan's state after the step) has; without a
    recorded state, the first value that changes the state."""
    for after in system.successors(transition, state):
        if recorded is None or all(after[v] == recorded[v] for v in transition.free):
            return after
    return None


def unplanned_successor(
    system: System, transition: CompiledTransition, state: State, bound: int
) -> dict[str, Value] | None:
    """The state after an automatic transition no plan step covers, or None where it is not
    enabled. A free action (`x := ?`) is the runner's choice: a value after which no
    specification is violated and the automatic transitions come to rest, where there is
    one (the first value that changes the state could keep the transition enabled for ever
    where another lets it rest); else the first such value that violates nothing; else the
    first that changes the state."""
    candidates = list(system.successors(transition, state))
    if len(candidates) <= 1 or not transition.free:
        return candidates[0] if candidates else None
    allowed = [c for c in candidates if not system.violated_specs(c)] or candidates
    for after in allowed:
        if _comes_to_rest(system, after, bound):
            return after
    return allowed[0]


def _comes_to_rest(system: System, state: State, bound: int) -> bool:
    """The automatic transitions, fired in rounds in model order with the first value that
    changes the state, stop firing within `bound` rounds (a state seen again at the start
    of a round is a circle: they never will)."""
    seen: set[tuple[Value, ...]] = set()
    for _ in range(bound + 1):
        key = tuple(state[n] for n in system.variables)
        if key in seen:
            return False
        seen.add(key)
        fired = False
        for transition in system.automatic:
            after = successor(system, transition, state, None)
            if after is not None:
                state, fired = after, True
        if not fired:
            return True
    return False


def _recorded(progress: PlanProgress | None, step: int | None) -> Mapping[str, Value] | None:
    if progress is None or step is None:
        return None
    return progress.plan.steps[step].state


def _planned_automatic(
    system: System, state: State, progress: PlanProgress | None
) -> tuple[int, CompiledTransition, dict[str, Value]] | None:
    """The plan's first ready step that is an automatic transition enabled now as the plan
    recorded it: where two automatic transitions are enabled and one disables the other,
    the planner chose which goes first (SEMANTICS §9, urgency), and the runner goes by it."""
    if progress is None:
        return None
    for index in progress.ready_steps():
        step = progress.plan.steps[index]
        transition = system.by_name.get(step.transition)
        if transition is None or transition.kind is not TransitionKind.AUTOMATIC:
            continue
        after = successor(system, transition, state, step.state)
        if after is not None:
            return index, transition, after
    return None


def settle(system: System, state: State, progress: PlanProgress | None, bound: int) -> Stepped:
    """Step 2: fire enabled automatic transitions until none is. Ready plan steps go first,
    in plan order (`_planned_automatic`); the others fire in rounds, one pass over them in
    model order, each taken if enabled at its turn. More than `bound` rounds that fired
    something is a livelock."""
    taken: list[Taken] = []
    rounds = 0
    while True:
        fired: list[str] = []
        for transition in system.automatic:
            while (planned := _planned_automatic(system, state, progress)) is not None:
                index, first, state = planned
                assert progress is not None
                progress = progress.happened(index)
                taken.append(Taken(first.name, first.kind, index))
                fired.append(first.name)
            step = None if progress is None else progress.earliest_pending(transition.name)
            after = successor(system, transition, state, _recorded(progress, step))
            if after is None and step is not None:
                # Not as the plan recorded it (a free choice): then as it can, off plan.
                step = None
            if step is None:
                after = unplanned_successor(system, transition, state, bound)
            if after is None:
                continue
            state = after
            in_order = progress is None
            if progress is not None and step is not None:
                in_order = progress.ready(step)
                progress = progress.happened(step)
            taken.append(Taken(transition.name, transition.kind, step, in_order))
            fired.append(transition.name)
        if not fired:
            return Stepped(state, progress, tuple(taken))
        rounds += 1
        if rounds > bound:
            names = tuple(dict.fromkeys(fired))
            return Stepped(state, progress, tuple(taken), Livelock(bound, names))


def run_plan(
    system: System,
    state: State,
    progress: PlanProgress | None,
    bound: int,
    disabled: frozenset[str] = frozenset(),
) -> Stepped:
    """Steps 2 and 3: the automatic fixpoint, then each controlled step the plan allows now
    and whose guard holds, in plan order, each followed by the fixpoint again. Effect steps
    are left to be awaited; `disabled` controlled transitions (an unavailable resource's) are
    not taken, nor is a step into a state that violates a resource specification."""
    settled = settle(system, state, progress, bound)
    taken = list(settled.taken)
    state, progress = settled.state, settled.progress
    if settled.livelock is not None:
        return Stepped(state, progress, tuple(taken), settled.livelock)
    while progress is not None:
        chosen = _next_controlled(system, state, progress, disabled)
        if chosen is None:
            break
        index, transition, after = chosen
        progress = progress.happened(index)
        taken.append(Taken(transition.name, transition.kind, index))
        settled = settle(system, after, progress, bound)
        taken.extend(settled.taken)
        state, progress = settled.state, settled.progress
        if settled.livelock is not None:
            return Stepped(state, progress, tuple(taken), settled.livelock)
    return Stepped(state, progress, tuple(taken))


def _next_controlled(
    system: System, state: State, progress: PlanProgress, disabled: frozenset[str]
) -> tuple[int, CompiledTransition, dict[str, Value]] | None:
    for index in progress.ready_steps():
        step = progress.plan.steps[index]
        transition = system.by_name.get(step.transition)
        if (
            transition is None
            or transition.kind is not TransitionKind.CONTROLLED
            or transition.name in disabled
        ):
            continue
        after = successor(system, transition, state, step.state)
        # the controller never commands a state that violates a specification (the world
        # may have moved since the plan was made: the step then waits for a new plan)
        if after is not None and not system.violated_specs(after):
            return index, transition, after
    return None
